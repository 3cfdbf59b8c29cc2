#pragma once

#include <string>

#include "pipeline/world/world.h"

namespace semexp::metrics::testing {

// An axis-aligned box part spanning [lo, hi].
inline world::Part BoxPart(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  world::Part part;
  part.shape = world::Shape::kBox;
  part.size = hi - lo;
  part.T_W_P = Transform::Identity();
  part.T_W_P.translation() = 0.5 * (lo + hi);
  return part;
}

// Appends a one-box object of class `class_id` to `world`.
inline void AddBox(world::World& world, const std::string& name, int class_id,
                   const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  world::Object object;
  object.name = name;
  object.class_name = name;
  object.class_id = class_id;
  object.instance_id = static_cast<int>(world.objects.size()) + 1;
  object.parts.push_back(BoxPart(lo, hi));
  world.objects.push_back(object);
}

// A world whose bounds box is [lo, hi]^3, without objects.
inline world::World EmptyWorld(double lo, double hi) {
  world::World world;
  world.bounds.min = Eigen::Vector3d::Constant(lo);
  world.bounds.max = Eigen::Vector3d::Constant(hi);
  return world;
}

}  // namespace semexp::metrics::testing
