#pragma once

// Poses of recorded datasets, sampled at other sensors' stamps (TUM ground truth, ROS poses/TF).

#include <optional>
#include <vector>

#include "pipeline/core/pose.h"

namespace semexp::import {

// A pose at a time stamp (seconds).
struct StampedPose {
  double stamp = 0;
  Transform T;  // e.g. T_W_C; frames are the caller's
};

// The pose at `stamp`: linear in position and slerp in rotation between the two poses around it
// (`poses` ascending by stamp; an exact stamp returns that pose). nullopt when `stamp` lies
// outside [first, last] or the neighbours are more than `max_gap` seconds apart.
std::optional<Transform> InterpolatePose(const std::vector<StampedPose>& poses, double stamp,
                                         double max_gap = 1e9);

}  // namespace semexp::import
