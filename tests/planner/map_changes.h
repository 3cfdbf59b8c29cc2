#pragma once

// Frames of changes made by hand to a tree, each with its list of map::NodeChange (key and depth
// of every node whose state changed), for the tests of the copies that follow the map.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <octomap/octomap_types.h>
#include <octomap/octomap_utils.h>

#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <random>

#include "pipeline/map/map_change.h"
#include "pipeline/map/semantic_octree.h"
#include "tests/planner/synthetic_room.h"

namespace semexp::planner::test {

// Depth of the node tree.search(key) finds: a leaf (16, or less when pruned), or, when the key is
// unknown, the missing child's (the depth below which nothing is stored). Descends as search does.
inline unsigned FoundDepth(const map::SemanticOcTree& tree, const octomap::OcTreeKey& key) {
  const map::SemanticOcTreeNode* node = tree.getRoot();
  if (node == nullptr) return 0;
  const unsigned depth = tree.getTreeDepth();
  for (unsigned d = 0; d < depth; ++d) {
    const unsigned pos = octomap::computeChildIdx(key, static_cast<int>(depth - 1 - d));
    if (!tree.nodeChildExists(node, pos)) return tree.nodeHasChildren(node) ? d + 1 : d;
    node = tree.getNodeChild(node, pos);
  }
  return depth;
}

inline map::NodeChange Change(const map::SemanticOcTree& tree, const octomap::OcTreeKey& key,
                              map::NodeChange::Kind kind) {
  map::NodeChange c;
  c.kind = kind;
  c.key = key;
  c.depth = static_cast<uint8_t>(FoundDepth(tree, key));
  return c;
}

// Random semantics on the node holding `key` (which must exist).
inline void RandomSemantics(map::SemanticOcTree& tree, const octomap::OcTreeKey& key,
                            std::mt19937& rng) {
  map::SemanticOcTreeNode* node = tree.search(key);
  node->label = static_cast<uint8_t>(rng() % 20);
  node->confidence = static_cast<float>(rng() % 100) / 100.0F;
  node->visits = static_cast<uint16_t>(rng() % 7);
}

// A frame of random edits around `centre_W` (within `radius` m; the caller puts some of them
// outside the box under test): single voxels set free or occupied with new semantics (pruning as
// OctoMap does), whole aligned cubes of 2^k voxels per axis set to one state so that they prune
// and then relabelled as one node (depth < 16), some then expanded again by a change of one of
// their voxels later in the same frame, and semantics-only edits on whatever node holds a key.
inline std::vector<map::NodeChange> RandomFrame(map::SemanticOcTree& tree,
                                                const Eigen::Vector3d& centre_W, double radius,
                                                std::mt19937& rng) {
  using Kind = map::NodeChange::Kind;
  std::vector<map::NodeChange> changes;
  std::uniform_real_distribution<double> off(-radius, radius);
  auto random_key = [&] {
    const Eigen::Vector3d p = centre_W + Eigen::Vector3d(off(rng), off(rng), off(rng));
    return tree.coordToKey(octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                            static_cast<float>(p.z())));
  };
  const float log_odds[] = {octomap::logodds(0.12), octomap::logodds(0.3), octomap::logodds(0.7),
                            octomap::logodds(0.97)};
  const int edits = 20 + static_cast<int>(rng() % 40);
  for (int e = 0; e < edits; ++e) {
    const octomap::OcTreeKey key = random_key();
    const float value = log_odds[rng() % 4];
    switch (rng() % 4) {
      case 0:
      case 1: {  // one voxel: occupancy, then (occupied) semantics on the node it ends up in
        tree.setNodeValue(key, value);
        if (value > 0) {
          RandomSemantics(tree, key, rng);
          changes.push_back(Change(tree, key, Kind::kOccupied));
        } else {
          map::NodeChange c = Change(tree, key, Kind::kFree);
          c.depth = 16;  // the voxel changed; its siblings (if it pruned) did not
          changes.push_back(c);
        }
        break;
      }
      case 2: {  // an aligned cube of 2^k voxels per axis to one state, pruned to one node
        const int k = 1 + static_cast<int>(rng() % 3);
        const int span = 1 << k;
        octomap::OcTreeKey corner = key;
        for (int a = 0; a < 3; ++a) {
          corner[a] = static_cast<octomap::key_type>(corner[a] & ~(span - 1));
        }
        for (int x = 0; x < span; ++x) {
          for (int y = 0; y < span; ++y) {
            for (int z = 0; z < span; ++z) {
              const octomap::OcTreeKey v(static_cast<octomap::key_type>(corner[0] + x),
                                         static_cast<octomap::key_type>(corner[1] + y),
                                         static_cast<octomap::key_type>(corner[2] + z));
              map::SemanticOcTreeNode* node = tree.setNodeValue(v, value, /*lazy_eval=*/true);
              node->label = 0;
              node->confidence = 0;
              node->visits = 0;
              node->topk = 0;
              changes.push_back(Change(tree, v, Kind::kFree));
            }
          }
        }
        tree.updateInnerOccupancy();
        tree.prune();
        if (FoundDepth(tree, corner) < 16) {  // relabel the pruned node as a whole
          RandomSemantics(tree, corner, rng);
          changes.push_back(Change(tree, corner, Kind::kSemantics));
          if (rng() % 2 == 0) {  // then one voxel of it again, which expands the node
            const octomap::OcTreeKey v(static_cast<octomap::key_type>(corner[0] + rng() % span),
                                       static_cast<octomap::key_type>(corner[1] + rng() % span),
                                       static_cast<octomap::key_type>(corner[2] + rng() % span));
            tree.setNodeValue(v, value > 0 ? log_odds[0] : log_odds[3]);
            map::NodeChange c = Change(tree, v, Kind::kFree);
            c.depth = 16;
            changes.push_back(c);
          }
        }
        break;
      }
      default: {  // semantics only, on whatever node holds the key (occupied or not)
        if (tree.search(key) == nullptr) break;
        RandomSemantics(tree, key, rng);
        changes.push_back(Change(tree, key, Kind::kSemantics));
        break;
      }
    }
  }
  return changes;
}

// A frame as the integrator makes one: rays of a fan from `origin_W` over the room's blocks,
// free updates along each ray and an occupied update with semantics at its hit, non-lazy (OctoMap
// prunes as it goes); every update that changed a node is listed.
inline std::vector<map::NodeChange> ScanFrame(map::SemanticOcTree& tree,
                                              const Eigen::Vector3d& origin_W, double yaw_deg,
                                              std::mt19937& rng) {
  using Kind = map::NodeChange::Kind;
  const std::vector<Block> blocks = RoomBlocks();
  std::vector<map::NodeChange> changes;
  const double deg = std::numbers::pi / 180;
  octomap::KeyRay ray;
  const auto o = origin_W.cast<float>();
  const octomap::point3d origin(o.x(), o.y(), o.z());
  for (double az = yaw_deg - 30; az <= yaw_deg + 30; az += 2.0) {
    for (double el = -22; el <= 22; el += 2.0) {
      const Eigen::Vector3d d(std::cos(el * deg) * std::cos(az * deg),
                              std::cos(el * deg) * std::sin(az * deg), std::sin(el * deg));
      Eigen::Vector3d end = origin_W + 4.0 * d;
      bool hit = false;
      for (double t = 0.02; t <= 4.0; t += 0.02) {
        const Eigen::Vector3d p = origin_W + t * d;
        if (HitBlock(blocks, p) != nullptr) {
          end = p;
          hit = true;
          break;
        }
      }
      const auto e = end.cast<float>();
      const octomap::point3d endpoint(e.x(), e.y(), e.z());
      if (!tree.computeRayKeys(origin, endpoint, ray)) continue;
      for (const octomap::OcTreeKey& key : ray) {
        const map::SemanticOcTreeNode* before = tree.search(key);
        const float old = before == nullptr ? 0.0F : before->getLogOdds();
        const bool known = before != nullptr;
        tree.updateNode(key, tree.getProbMissLog());
        const map::SemanticOcTreeNode* after = tree.search(key);
        if (!known || after->getLogOdds() != old) {
          map::NodeChange c = Change(tree, key, Kind::kFree);
          c.depth = 16;
          changes.push_back(c);
        }
      }
      if (hit) {
        const octomap::OcTreeKey key = tree.coordToKey(endpoint);
        tree.updateNode(key, tree.getProbHitLog());
        map::SemanticOcTreeNode* node = tree.search(key);
        node->label = static_cast<uint8_t>(1 + rng() % 20);
        node->confidence = 0.5F + static_cast<float>(rng() % 50) / 100.0F;
        node->visits = static_cast<uint16_t>(node->visits + 1);
        changes.push_back(Change(tree, key, Kind::kOccupied));
      }
    }
  }
  return changes;
}

}  // namespace semexp::planner::test
