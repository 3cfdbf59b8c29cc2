#pragma once

#include "pipeline/planner/rrt.h"
#include "pipeline/planner/utility.h"
#include "pipeline/planner/visibility.h"

namespace semexp::planner {

// `utility`'s gain of each view, the views spread over `visibility`'s threads: what the RRT asks
// for its candidates (explore's loop and replay). `visibility` and `params` must outlive it.
Rrt::GainBatch UtilityGains(const Visibility& visibility, Utility utility,
                            const UtilityParams& params, double resolution);

}  // namespace semexp::planner
