#include "pipeline/planner/rrt.h"

#include <cmath>
#include <numbers>

#include "pipeline/core/error.h"

namespace semexp::planner {

void PlannerOptions::Check() const {
  if (min_nodes < 1) throw UsageError("--min-nodes", "expected >= 1");
  if (max_nodes < min_nodes) throw UsageError("--max-nodes", "expected >= min-nodes");
  if (!(extension_range > 0)) throw UsageError("--extension-range", "expected > 0");
  if (!(collision_box > 0)) throw UsageError("--collision-box", "expected > 0");
  if (!(collision_overshoot >= 0 && collision_overshoot <= 10)) {
    throw UsageError("--collision-overshoot", "expected 0 to 10 m");
  }
  if (max_samples < max_nodes) throw UsageError("--max-samples", "expected >= max-nodes");
}

Rrt::Rrt(const map::SemanticOcTree& tree, const world::Aabb& bounds_W,
         const PlannerOptions& options)
    : tree_(tree), bounds_W_(bounds_W), options_(options) {}

bool Rrt::BoxFree(const Eigen::Vector3d& centre_W, const Eigen::Vector3d& vehicle_W) const {
  const double h = 0.5 * options_.collision_box;
  const Eigen::Vector3d lo = centre_W.array() - h;
  const Eigen::Vector3d hi = centre_W.array() + h;
  if ((lo.array() < bounds_W_.min.array()).any() || (hi.array() > bounds_W_.max.array()).any()) {
    return false;
  }
  // The vehicle's own box (with a voxel of slack) is free by construction: it is there.
  const double own = h + 2 * tree_.getResolution();
  const octomap::OcTreeKey k_lo = tree_.coordToKey(lo.x(), lo.y(), lo.z());
  const octomap::OcTreeKey k_hi = tree_.coordToKey(hi.x(), hi.y(), hi.z());
  octomap::OcTreeKey key;
  for (unsigned x = k_lo[0]; x <= k_hi[0]; ++x) {
    for (unsigned y = k_lo[1]; y <= k_hi[1]; ++y) {
      for (unsigned z = k_lo[2]; z <= k_hi[2]; ++z) {
        key[0] = static_cast<octomap::key_type>(x);
        key[1] = static_cast<octomap::key_type>(y);
        key[2] = static_cast<octomap::key_type>(z);
        const map::SemanticOcTreeNode* node = tree_.search(key);
        if (node != nullptr) {
          if (tree_.isNodeOccupied(node)) return false;
          continue;
        }
        const octomap::point3d c = tree_.keyToCoord(key);
        const Eigen::Vector3d d(c.x() - vehicle_W.x(), c.y() - vehicle_W.y(),
                                c.z() - vehicle_W.z());
        if (d.cwiseAbs().maxCoeff() > own) return false;  // unknown: a possible obstacle
      }
    }
  }
  return true;
}

bool Rrt::EdgeFree(const Eigen::Vector3d& from_W, const Eigen::Vector3d& to_W,
                   const Eigen::Vector3d& vehicle_W) const {
  const double edge = (to_W - from_W).norm();
  const Eigen::Vector3d end_W =
      edge > 0 ? Eigen::Vector3d(to_W + (to_W - from_W) * (options_.collision_overshoot / edge))
               : to_W;
  const double length = (end_W - from_W).norm();
  const double step = 0.5 * tree_.getResolution();
  const int n = std::max(1, static_cast<int>(std::ceil(length / step)));
  for (int i = 0; i <= n; ++i) {
    if (!BoxFree(from_W + (end_W - from_W) * (static_cast<double>(i) / n), vehicle_W)) return false;
  }
  return true;
}

Plan Rrt::Grow(const View& root, const std::vector<View>& reseed,
               const std::function<double(const View&)>& gain, const UtilityParams& params,
               std::mt19937_64& rng) const {
  const GainBatch one_by_one = [&](const std::vector<View>& views, std::vector<double>& gains) {
    for (size_t i = 0; i < views.size(); ++i) gains[i] = gain(views[i]);
  };
  return Grow(root, reseed, one_by_one, params, rng);
}

namespace {

// A growing plan's gains: nodes from `pending` on have none yet; Evaluate asks for theirs in one
// batch, then sets their branch gains in node order (a parent comes first) and the best node.
class PlanGains {
 public:
  PlanGains(const Rrt::GainBatch& gains, const UtilityParams& params)
      : gains_(gains), params_(params) {}

  void Evaluate(Plan& plan) {
    if (pending_ == plan.nodes.size()) return;
    views_.clear();
    for (size_t i = pending_; i < plan.nodes.size(); ++i) views_.push_back(plan.nodes[i].view);
    values_.assign(views_.size(), 0.0);
    gains_(views_, values_);
    for (size_t i = pending_; i < plan.nodes.size(); ++i) {
      TreeNode& node = plan.nodes[i];
      node.gain = values_[i - pending_];
      node.branch_gain = plan.nodes[static_cast<size_t>(node.parent)].branch_gain +
                         DiscountedGain(node.gain, node.path_length, params_);
      if (node.branch_gain > best_gain_) {
        best_gain_ = node.branch_gain;
        plan.best = static_cast<int>(i);
      }
    }
    pending_ = plan.nodes.size();
  }
  double best_gain() const { return best_gain_; }

 private:
  const Rrt::GainBatch& gains_;
  const UtilityParams& params_;
  double best_gain_ = 0;
  size_t pending_ = 1;  // the root has no gain
  std::vector<View> views_;
  std::vector<double> values_;
};

void AddNode(Plan& plan, const View& view, int parent, bool reseeded) {
  TreeNode node;
  node.view = view;
  node.parent = parent;
  node.reseeded = reseeded;
  const TreeNode& p = plan.nodes[static_cast<size_t>(parent)];
  node.path_length = p.path_length + (view.position_W - p.view.position_W).norm();
  plan.nodes.push_back(node);
}

// The node nearest to `sample` (ties: the earlier) and its squared distance.
int NearestNode(const Plan& plan, const Eigen::Vector3d& sample, double* d2_out) {
  int nearest = 0;
  double nearest_d2 = 1e300;
  for (size_t i = 0; i < plan.nodes.size(); ++i) {
    const double d2 = (plan.nodes[i].view.position_W - sample).squaredNorm();
    if (d2 < nearest_d2) {
      nearest_d2 = d2;
      nearest = static_cast<int>(i);
    }
  }
  *d2_out = nearest_d2;
  return nearest;
}

}  // namespace

Plan Rrt::Grow(const View& root, const std::vector<View>& reseed, const GainBatch& gains,
               const UtilityParams& params, std::mt19937_64& rng) const {
  Plan plan;
  plan.nodes.push_back({root, -1, 0, 0, 0, false});
  const Eigen::Vector3d vehicle = root.position_W;
  PlanGains plan_gains(gains, params);
  // The rest of the previous best branch, while it is still collision-free.
  int parent = 0;
  for (const View& view : reseed) {
    const Eigen::Vector3d& from = plan.nodes[static_cast<size_t>(parent)].view.position_W;
    if (!EdgeFree(from, view.position_W, vehicle)) break;
    AddNode(plan, view, parent, true);
    parent = static_cast<int>(plan.nodes.size()) - 1;
  }

  const Eigen::Vector3d size = bounds_W_.max - bounds_W_.min;
  while (true) {
    const int grown = static_cast<int>(plan.nodes.size()) - 1;
    if (grown >= options_.min_nodes) {
      plan_gains.Evaluate(plan);  // the stopping rule needs every gain so far
      if (plan_gains.best_gain() > 0) break;
    }
    if (grown >= options_.max_nodes) break;
    if (plan.samples >= options_.max_samples) break;
    ++plan.samples;
    const Eigen::Vector3d sample(bounds_W_.min.x() + Uniform01(rng) * size.x(),
                                 bounds_W_.min.y() + Uniform01(rng) * size.y(),
                                 bounds_W_.min.z() + Uniform01(rng) * size.z());
    const double yaw = (2 * Uniform01(rng) - 1) * std::numbers::pi;
    double nearest_d2 = 0;
    const int nearest = NearestNode(plan, sample, &nearest_d2);
    const Eigen::Vector3d& from = plan.nodes[static_cast<size_t>(nearest)].view.position_W;
    Eigen::Vector3d to = sample;
    const double d = std::sqrt(nearest_d2);
    if (d > options_.extension_range) to = from + (sample - from) * (options_.extension_range / d);
    if (d < 1e-9 || !EdgeFree(from, to, vehicle)) continue;
    AddNode(plan, {to, yaw}, nearest, false);
  }
  plan_gains.Evaluate(plan);  // nodes grown before a limit stopped the loop
  plan.found = plan_gains.best_gain() > 0;
  for (int i = plan.best; i >= 0; i = plan.nodes[static_cast<size_t>(i)].parent) {
    plan.branch.insert(plan.branch.begin(), i);
  }
  return plan;
}

}  // namespace semexp::planner
