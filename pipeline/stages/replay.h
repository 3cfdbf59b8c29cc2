#pragma once

#include <string>
#include <utility>
#include <vector>

namespace CLI {
class App;
}
namespace semexp::app {
struct StageContext;
}

namespace semexp::stages {

// verify: every recorded decision must be reproduced; counterfactual: every recorded candidate is
// scored with all seven utilities.
enum class ReplayMode { kVerify, kCounterfactual };

// Options of semexp-replay.
struct ReplayOptions {
  ReplayMode mode = ReplayMode::kVerify;
};

// Adds every replay option to `cli` (--mode verify | counterfactual).
void AddReplayOptions(CLI::App& cli, ReplayOptions& options);

// Re-fuses an explored run's clouds iteration by iteration and re-runs the planner with the
// options and seed the run recorded. verify: every recorded decision must be reproduced (Error
// naming the first iteration that differs). counterfactual: scores each iteration's recorded
// candidates with all seven utilities into run.db candidate_scores.
void RunReplay(const ReplayOptions& options, app::StageContext& ctx);

}  // namespace semexp::stages
