#pragma once

#include <string>

namespace semexp::app {
struct StageContext;
}

namespace semexp::stages {

// Options of semexp-replay.
struct ReplayOptions {
  std::string mode = "verify";  // verify | counterfactual
  void Check() const;           // throws UsageError naming the option
};

// Re-fuses an explored run's clouds iteration by iteration and re-runs the planner with the
// options and seed the run recorded. verify: every recorded decision must be reproduced (Error
// naming the first iteration that differs). counterfactual: scores each iteration's recorded
// candidates with all seven utilities into run.db candidate_scores.
void RunReplay(const ReplayOptions& options, app::StageContext& ctx);

}  // namespace semexp::stages
