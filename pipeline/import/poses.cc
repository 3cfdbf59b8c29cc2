#include "pipeline/import/poses.h"

#include <algorithm>

namespace semexp::import {

std::optional<Transform> InterpolatePose(const std::vector<StampedPose>& poses, double stamp,
                                         double max_gap) {
  if (poses.empty() || !(stamp >= poses.front().stamp) || !(stamp <= poses.back().stamp)) {
    return std::nullopt;
  }
  // First pose with stamp >= `stamp`; it exists since stamp <= last.
  const auto after = std::lower_bound(poses.begin(), poses.end(), stamp,
                                      [](const StampedPose& p, double t) { return p.stamp < t; });
  if (after->stamp == stamp) return after->T;
  const auto before = after - 1;  // after != begin: stamp > first
  const double gap = after->stamp - before->stamp;
  if (gap > max_gap) return std::nullopt;

  const double s = (stamp - before->stamp) / gap;
  const Eigen::Quaterniond q0(before->T.linear());
  const Eigen::Quaterniond q1(after->T.linear());
  Transform T = Transform::Identity();
  T.linear() = q0.slerp(s, q1).normalized().toRotationMatrix();  // slerp takes the short arc
  T.translation() = (1 - s) * before->T.translation() + s * after->T.translation();
  return T;
}

}  // namespace semexp::import
