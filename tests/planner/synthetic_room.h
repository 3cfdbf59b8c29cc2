#pragma once

// A partly explored 6 x 6 x 2.5 m room at 0.15 m: walls, a partial wall, furniture and two
// persons, scanned from three poses over limited fans, so that the map holds free space, labelled
// surfaces of mixed confidence and visits, and unknown space behind objects and out of the fans.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <octomap/octomap_types.h>

#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "pipeline/map/semantic_octree.h"
#include "pipeline/planner/view.h"
#include "pipeline/world/world.h"

namespace semexp::planner::test {

struct Block {
  Eigen::Vector3d min;
  Eigen::Vector3d max;
  uint8_t label;  // class id + 1
  bool Contains(const Eigen::Vector3d& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

inline world::Aabb RoomBounds() {
  world::Aabb box;
  box.min = Eigen::Vector3d(0, 0, 0);
  box.max = Eigen::Vector3d(6, 6, 2.5);
  return box;
}

inline std::vector<Block> RoomBlocks() {
  constexpr uint8_t kWall = 1, kFloor = 4, kCeiling = 6, kTable = 16, kShelf = 25, kPerson = 13,
                    kChair = 20;
  return {
      {{0, 0, 0}, {0.15, 6, 2.5}, kWall},        {{5.85, 0, 0}, {6, 6, 2.5}, kWall},
      {{0, 0, 0}, {6, 0.15, 2.5}, kWall},        {{0, 5.85, 0}, {6, 6, 2.5}, kWall},
      {{0, 0, 0}, {6, 6, 0.15}, kFloor},         {{0, 0, 2.35}, {6, 6, 2.5}, kCeiling},
      {{2.9, 2.5, 0}, {3.05, 6, 2.5}, kWall},    {{1.5, 1.5, 0}, {2.5, 2.3, 0.8}, kTable},
      {{4.6, 0.5, 0}, {5.0, 2.0, 2.0}, kShelf},  {{1.2, 4.2, 0}, {1.6, 4.6, 1.8}, kPerson},
      {{4.3, 4.0, 0}, {4.7, 4.4, 1.7}, kPerson}, {{4.0, 2.5, 0}, {4.5, 3.0, 0.9}, kChair},
  };
}

inline const Block* HitBlock(const std::vector<Block>& blocks, const Eigen::Vector3d& p) {
  for (const Block& b : blocks) {
    if (b.Contains(p)) return &b;
  }
  return nullptr;
}

// Scans the room from three poses (fans of rays marched in 2 cm steps; hits insert occupied, rays
// without a hit within 5 m carve free space only), then labels the occupied voxels with their
// block's class and seeded confidence and visits (one in ten left unlabelled).
inline map::SemanticOcTree MakeRoom(uint32_t seed = 7) {
  map::SemanticOcTree tree(0.15);
  const std::vector<Block> blocks = RoomBlocks();
  struct Scan {
    Eigen::Vector3d origin;
    double yaw_from_deg, yaw_to_deg;
  };
  const Scan scans[] = {
      {{1.0, 1.0, 1.2}, 0, 90}, {{4.0, 3.5, 1.5}, 90, 200}, {{1.0, 3.0, 1.0}, -30, 40}};
  const double deg = std::numbers::pi / 180;
  for (const Scan& scan : scans) {
    for (double az = scan.yaw_from_deg; az <= scan.yaw_to_deg; az += 1.0) {
      for (double el = -35; el <= 35; el += 1.5) {
        const Eigen::Vector3d d(std::cos(el * deg) * std::cos(az * deg),
                                std::cos(el * deg) * std::sin(az * deg), std::sin(el * deg));
        const auto o = scan.origin.cast<float>();
        const octomap::point3d origin(o.x(), o.y(), o.z());
        bool hit = false;
        for (double t = 0.02; t <= 5.0; t += 0.02) {
          const Eigen::Vector3d p = scan.origin + t * d;
          if (HitBlock(blocks, p) != nullptr) {
            tree.insertRay(origin,
                           octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                            static_cast<float>(p.z())));
            hit = true;
            break;
          }
        }
        if (!hit) {
          const Eigen::Vector3f end = (scan.origin + 5.1 * d).cast<float>();
          tree.insertRay(origin, octomap::point3d(end.x(), end.y(), end.z()), 5.0);
        }
      }
    }
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> confidence(0.3F, 1.0F);
  std::uniform_int_distribution<int> visits(0, 5);
  std::uniform_int_distribution<int> tenth(0, 9);
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const octomap::point3d c = it.getCoordinate();
    const Block* block = nullptr;
    // The block holding the voxel centre, else one within half a voxel (surface voxels).
    for (double r : {0.0, 0.075}) {
      for (int a = 0; a < 27 && block == nullptr; ++a) {
        const Eigen::Vector3d p(c.x() + r * (a % 3 - 1), c.y() + r * (a / 3 % 3 - 1),
                                c.z() + r * (a / 9 - 1));
        block = HitBlock(blocks, p);
      }
    }
    const bool unlabelled = tenth(rng) == 0;
    it->label = (block == nullptr || unlabelled) ? 0 : block->label;
    it->confidence = it->label == 0 ? 0.0F : confidence(rng);
    it->visits = static_cast<uint16_t>(visits(rng));
  }
  return tree;
}

// `count` random views in known free space of the room, random yaw.
inline std::vector<View> RandomFreeViews(const map::SemanticOcTree& tree, int count,
                                         std::mt19937& rng) {
  std::uniform_real_distribution<double> x(0.4, 5.6), y(0.4, 5.6), z(0.4, 2.1),
      yaw(-std::numbers::pi, std::numbers::pi);
  std::vector<View> views;
  while (static_cast<int>(views.size()) < count) {
    const View view{Eigen::Vector3d(x(rng), y(rng), z(rng)), yaw(rng)};
    const auto* node = tree.search(view.position_W.x(), view.position_W.y(), view.position_W.z());
    if (node != nullptr && !tree.isNodeOccupied(node)) views.push_back(view);
  }
  return views;
}

}  // namespace semexp::planner::test
