// A Visibility kept across planning iterations and updated with each frame's changes gives the
// sets of one built afresh on the same tree: both evaluators, on one and two threads.
#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "pipeline/planner/raycast.h"
#include "pipeline/planner/visibility.h"
#include "tests/planner/map_changes.h"
#include "tests/planner/synthetic_room.h"

namespace semexp::planner {
namespace {

void ExpectSameSet(const VisibleSet& a, const VisibleSet& b, const char* what, int frame,
                   size_t view) {
  ASSERT_EQ(a.voxels.size(), b.voxels.size()) << what << " frame " << frame << " view " << view;
  for (size_t i = 0; i < a.voxels.size(); ++i) {
    const VisibleVoxel& x = a.voxels[i];
    const VisibleVoxel& y = b.voxels[i];
    ASSERT_EQ(x.key, y.key) << what << " frame " << frame << " view " << view << " voxel " << i;
    ASSERT_EQ(x.state, y.state) << what << " frame " << frame << " view " << view;
    ASSERT_EQ(x.p_occ, y.p_occ) << what << " frame " << frame << " view " << view;
    ASSERT_EQ(x.label, y.label) << what << " frame " << frame << " view " << view;
    ASSERT_EQ(x.confidence, y.confidence) << what << " frame " << frame << " view " << view;
    ASSERT_EQ(x.visits, y.visits) << what << " frame " << frame << " view " << view;
    ASSERT_EQ(x.p_vis, y.p_vis) << what << " frame " << frame << " view " << view;
  }
}

// The frames: integrator-like scans and random edits (pruned nodes, edits outside the box), in
// turn, on a partly explored room.
std::vector<map::NodeChange> NextFrame(map::SemanticOcTree& tree, int frame, std::mt19937& rng) {
  std::uniform_real_distribution<double> x(0.5, 5.5), z(0.4, 2.1), yaw(-180, 180);
  if (frame % 2 == 0) {
    return test::ScanFrame(tree, Eigen::Vector3d(x(rng), x(rng), z(rng)), yaw(rng), rng);
  }
  return test::RandomFrame(tree, Eigen::Vector3d(x(rng), x(rng), z(rng)), 1.5, rng);
}

struct Case {
  Evaluator evaluator;
  int levels;
  int threads;
};

class PersistentVisibility : public ::testing::TestWithParam<Case> {};

TEST_P(PersistentVisibility, UpdatedGivesTheSetsOfOneBuiltAfresh) {
  const Case c = GetParam();
  map::SemanticOcTree tree = test::MakeRoom();
  const world::Aabb bounds = test::RoomBounds();
  RaycastOptions options;
  options.levels = c.levels;
  Visibility persistent(tree, bounds, ViewModel{}, c.evaluator, options, c.threads);
  std::mt19937 rng(23);
  size_t seen = 0;
  for (int frame = 0; frame < 8; ++frame) {
    persistent.Update(NextFrame(tree, frame, rng));
    const Visibility fresh(tree, bounds, ViewModel{}, c.evaluator, options, c.threads);
    const std::vector<View> views = test::RandomFreeViews(tree, 6, rng);
    std::vector<VisibleSet> batch(views.size());
    persistent.ForEachVisible(views, [&](size_t i, const VisibleSet& s) { batch[i] = s; });
    for (size_t i = 0; i < views.size(); ++i) {
      const VisibleSet expected = fresh.Visible(views[i]);
      seen += expected.size();
      ExpectSameSet(persistent.Visible(views[i]), expected, "Visible", frame, i);
      ExpectSameSet(batch[i], expected, "ForEachVisible", frame, i);
    }
  }
  EXPECT_GT(seen, 5000U);  // the views see something
}

INSTANTIATE_TEST_SUITE_P(
    Evaluators, PersistentVisibility,
    ::testing::Values(Case{Evaluator::kRaycast, 1, 1}, Case{Evaluator::kRaycast, 1, 2},
                      Case{Evaluator::kRaycast, 4, 2}, Case{Evaluator::kExhaustive, 1, 1},
                      Case{Evaluator::kExhaustive, 1, 2}),
    [](const ::testing::TestParamInfo<Case>& param) {
      return std::string(EvaluatorName(param.param.evaluator)) + "_levels" +
             std::to_string(param.param.levels) + "_threads" + std::to_string(param.param.threads);
    });

// The one-shot evaluator owns its map, and updates it the same way; one on a shared map cannot.
TEST(PersistentRaycast, OneShotEvaluatorUpdatesItsOwnMap) {
  map::SemanticOcTree tree = test::MakeRoom();
  const world::Aabb bounds = test::RoomBounds();
  RaycastEvaluator own(tree, bounds, ViewModel{});
  std::mt19937 rng(29);
  for (int frame = 0; frame < 4; ++frame) {
    own.Update(tree, NextFrame(tree, frame, rng));
    const RaycastEvaluator fresh(tree, bounds, ViewModel{});
    for (const View& v : test::RandomFreeViews(tree, 4, rng)) {
      ExpectSameSet(own.Visible(v), fresh.Visible(v), "one-shot", frame, 0);
    }
  }
  const RaycastMap shared(tree, bounds);
  RaycastEvaluator on_shared(shared, ViewModel{});
  EXPECT_THROW(on_shared.Update(tree, {}), std::logic_error);
}

// Without the updates the copy is stale: the test above would notice a missing Update.
TEST(PersistentRaycast, WithoutUpdateTheSetsGoStale) {
  map::SemanticOcTree tree = test::MakeRoom();
  const world::Aabb bounds = test::RoomBounds();
  const Visibility stale(tree, bounds, ViewModel{}, Evaluator::kRaycast);
  std::mt19937 rng(31);
  for (int frame = 0; frame < 4; ++frame) NextFrame(tree, frame, rng);
  const Visibility fresh(tree, bounds, ViewModel{}, Evaluator::kRaycast);
  int differ = 0;
  for (const View& v : test::RandomFreeViews(tree, 8, rng)) {
    const VisibleSet a = stale.Visible(v);
    const VisibleSet b = fresh.Visible(v);
    bool same = a.size() == b.size();
    for (size_t i = 0; same && i < a.size(); ++i) {
      same = a.voxels[i].key == b.voxels[i].key && a.voxels[i].p_vis == b.voxels[i].p_vis &&
             a.voxels[i].label == b.voxels[i].label && a.voxels[i].p_occ == b.voxels[i].p_occ;
    }
    differ += same ? 0 : 1;
  }
  EXPECT_GT(differ, 0);
}

}  // namespace
}  // namespace semexp::planner
