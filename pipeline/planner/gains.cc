#include "pipeline/planner/gains.h"

namespace semexp::planner {

Rrt::GainBatch UtilityGains(const Visibility& visibility, Utility utility,
                            const UtilityParams& params, double resolution) {
  return [&visibility, utility, &params, resolution](const std::vector<View>& views,
                                                     std::vector<double>& gains) {
    visibility.ForEachVisible(views, [&](size_t i, const VisibleSet& visible) {
      gains[i] = Gain(utility, visible, params, resolution);
    });
  };
}

}  // namespace semexp::planner
