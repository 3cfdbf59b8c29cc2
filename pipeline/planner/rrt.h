#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "pipeline/map/semantic_octree.h"
#include "pipeline/planner/utility.h"
#include "pipeline/planner/view.h"
#include "pipeline/world/world.h"

namespace semexp::planner {

// Options of the receding-horizon RRT (schemas/utilities.md, after Bircher et al.; defaults = the
// authors' configuration).
struct PlannerOptions {
  int min_nodes = 15;            // N_max: grow at least this many nodes ...
  int max_nodes = 400;           // N_TOL: ... and give up here if no node has gain
  double extension_range = 1.0;  // longest edge (m)
  double collision_box = 0.25;   // edge of the box swept along every edge (m)
  double collision_overshoot = 0;  // the sweep goes on this far past the edge's end (m; the
                                   // authors' code: 0.5)
  int max_samples = 20000;       // sampling attempts per plan before giving up
  void Check() const;            // throws UsageError naming the option
};

// One node of the planning tree.
struct TreeNode {
  View view;
  int parent = -1;         // index into Plan::nodes; -1 for the root
  double gain = 0;         // utility of this view (m³)
  double branch_gain = 0;  // Σ over root..this of gain · exp(−λ · path length)
  double path_length = 0;  // along the tree from the root (m)
  bool reseeded = false;   // from the previous plan's best branch
};

struct Plan {
  std::vector<TreeNode> nodes;  // nodes[0] is the root (the current view)
  int best = 0;                 // node with the largest branch gain (ties: the earlier)
  bool found = false;           // some node has a positive branch gain
  std::vector<int> branch;      // root → best
  int samples = 0;              // sampling attempts made
};

// Uniform doubles in [0, 1) from the top 53 bits: the same on every standard library.
inline double Uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// Grows the RRT in known free space of `tree` inside `bounds`: samples uniformly in the box with
// random yaw, steers from the nearest node by at most the extension range, accepts an edge when
// the collision box swept along it stays inside the box in known free voxels (unknown counts as
// collision, except within the vehicle's own box around the root, which it occupies).
class Rrt {
 public:
  Rrt(const map::SemanticOcTree& tree, const world::Aabb& bounds_W, const PlannerOptions& options);

  // Sets gains[i] to the utility of views[i] (gains has views.size() elements).
  using GainBatch = std::function<void(const std::vector<View>& views, std::vector<double>& gains)>;

  // `gains` evaluates views' utilities; `reseed` are the previous plan's best-branch views after
  // the one flown to (they re-enter the tree as a chain from the root while their edges stay
  // free). Gains are asked for in batches (the first min_nodes nodes at once, then one node at a
  // time while none has gain): they neither steer the sampling nor draw from `rng`, so the plan
  // is the one a node-by-node evaluation gives.
  Plan Grow(const View& root, const std::vector<View>& reseed, const GainBatch& gains,
            const UtilityParams& params, std::mt19937_64& rng) const;
  // The same, one view at a time.
  Plan Grow(const View& root, const std::vector<View>& reseed,
            const std::function<double(const View&)>& gain, const UtilityParams& params,
            std::mt19937_64& rng) const;

  bool EdgeFree(const Eigen::Vector3d& from_W, const Eigen::Vector3d& to_W,
                const Eigen::Vector3d& vehicle_W) const;

 private:
  bool BoxFree(const Eigen::Vector3d& centre_W, const Eigen::Vector3d& vehicle_W) const;

  const map::SemanticOcTree& tree_;
  world::Aabb bounds_W_;
  PlannerOptions options_;
};

}  // namespace semexp::planner
