#pragma once

#include "pipeline/stages/explore_options.h"

namespace semexp::app {
struct StageContext;
}

namespace semexp::stages {

// The closed loop: take-off turn, then plan → move → render → segment → annotate → fuse per
// iteration. Writes RUN/flight, RUN/map/explore_final.ot and run.db iterations/candidates.
void RunExplore(ExploreOptions options, app::StageContext& ctx);

}  // namespace semexp::stages
