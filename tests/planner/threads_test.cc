// Gain evaluation spread over threads: the same visible sets, and the RRT's batched gains the
// same plans, as one view at a time on one thread.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "pipeline/planner/exhaustive.h"
#include "pipeline/planner/rrt.h"
#include "pipeline/planner/utility.h"
#include "pipeline/planner/visibility.h"
#include "tests/planner/synthetic_room.h"

namespace semexp::planner {
namespace {

void ExpectSameSet(const VisibleSet& a, const VisibleSet& b) {
  ASSERT_EQ(a.voxels.size(), b.voxels.size());
  for (size_t i = 0; i < a.voxels.size(); ++i) {
    const VisibleVoxel& x = a.voxels[i];
    const VisibleVoxel& y = b.voxels[i];
    ASSERT_EQ(x.key, y.key) << i;
    ASSERT_EQ(x.state, y.state) << i;
    ASSERT_EQ(x.p_occ, y.p_occ) << i;
    ASSERT_EQ(x.label, y.label) << i;
    ASSERT_EQ(x.confidence, y.confidence) << i;
    ASSERT_EQ(x.visits, y.visits) << i;
    ASSERT_EQ(x.p_vis, y.p_vis) << i;
  }
}

TEST(VisibilityThreads, ForEachVisibleGivesTheSetsOfVisibleOnAnyThreadCount) {
  const map::SemanticOcTree tree = test::MakeRoom();
  const world::Aabb bounds = test::RoomBounds();
  std::mt19937 rng(11);
  const std::vector<View> views = test::RandomFreeViews(tree, 9, rng);
  for (const Evaluator evaluator : {Evaluator::kRaycast, Evaluator::kExhaustive}) {
    const Visibility one(tree, bounds, ViewModel{}, evaluator);
    std::vector<VisibleSet> expected;
    for (const View& v : views) expected.push_back(one.Visible(v));
    size_t seen = 0;
    for (const VisibleSet& s : expected) seen += s.voxels.size();
    ASSERT_GT(seen, 1000U);  // the views see something
    for (int threads : {1, 2, 3}) {
      const Visibility many(tree, bounds, ViewModel{}, evaluator, {}, threads);
      EXPECT_EQ(many.threads(), threads);
      std::vector<VisibleSet> got(views.size());
      std::vector<int> calls(views.size(), 0);
      many.ForEachVisible(views, [&](size_t i, const VisibleSet& s) {
        got[i] = s;
        ++calls[i];
      });
      for (size_t i = 0; i < views.size(); ++i) {
        EXPECT_EQ(calls[i], 1) << EvaluatorName(evaluator) << " " << threads << " view " << i;
        ExpectSameSet(got[i], expected[i]);
      }
    }
  }
}

void ExpectSamePlan(const Plan& a, const Plan& b) {
  EXPECT_EQ(a.best, b.best);
  EXPECT_EQ(a.found, b.found);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.branch, b.branch);
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (size_t i = 0; i < a.nodes.size(); ++i) {
    EXPECT_EQ(a.nodes[i].view.position_W, b.nodes[i].view.position_W) << i;
    EXPECT_EQ(a.nodes[i].view.yaw, b.nodes[i].view.yaw) << i;
    EXPECT_EQ(a.nodes[i].parent, b.nodes[i].parent) << i;
    EXPECT_EQ(a.nodes[i].gain, b.nodes[i].gain) << i;
    EXPECT_EQ(a.nodes[i].branch_gain, b.nodes[i].branch_gain) << i;
    EXPECT_EQ(a.nodes[i].reseeded, b.nodes[i].reseeded) << i;
  }
}

// The batched Grow asks for the first min_nodes gains at once and then one at a time while no node
// has gain; node by node, every gain is asked for as its node is added. Same plan either way,
// with the utility's gains and with gains that stay 0 for the first 40 nodes.
TEST(RrtBatch, BatchedGainsGiveTheNodeByNodePlan) {
  const map::SemanticOcTree tree = test::MakeRoom();
  const world::Aabb bounds = test::RoomBounds();
  const Rrt rrt(tree, bounds, PlannerOptions{});
  const UtilityParams params;
  const double res = tree.getResolution();
  const Visibility visibility(tree, bounds, ViewModel{}, Evaluator::kRaycast, {}, 2);
  std::mt19937 pick(5);
  const View root = test::RandomFreeViews(tree, 1, pick).front();
  for (const bool late_gain : {false, true}) {
    int asked = 0;
    std::vector<size_t> batches;
    auto gain_of = [&](const VisibleSet& s, int node) {
      const double g = Gain(Utility::kVolumetric, s, params, res);
      return late_gain && node < 40 ? 0.0 : g;
    };
    const Plan single = [&] {
      std::mt19937_64 rng(21);
      int node = 0;
      return rrt.Grow(
          root, {}, [&](const View& v) { return gain_of(visibility.Visible(v), node++); }, params,
          rng);
    }();
    std::mt19937_64 rng(21);
    const Plan batched = rrt.Grow(
        root, {},
        [&](const std::vector<View>& views, std::vector<double>& gains) {
          batches.push_back(views.size());
          const int first = asked;
          asked += static_cast<int>(views.size());
          visibility.ForEachVisible(views, [&](size_t i, const VisibleSet& s) {
            gains[i] = gain_of(s, first + static_cast<int>(i));
          });
        },
        params, rng);
    ExpectSamePlan(single, batched);
    EXPECT_TRUE(batched.found);
    ASSERT_FALSE(batches.empty());
    EXPECT_EQ(batches.front(), static_cast<size_t>(PlannerOptions{}.min_nodes));
    if (late_gain) {
      EXPECT_GE(batched.nodes.size(), 41U);  // grown one at a time past node 40
      EXPECT_EQ(batches.back(), 1U);
    }
  }
}

}  // namespace
}  // namespace semexp::planner
