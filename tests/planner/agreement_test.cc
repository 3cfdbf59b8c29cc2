// The raycast evaluator against the exhaustive one on a synthetic room (0.15 m voxels).
#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "pipeline/planner/exhaustive.h"
#include "pipeline/planner/raycast.h"
#include "pipeline/planner/utility.h"
#include "tests/planner/synthetic_room.h"

namespace semexp::planner {
namespace {

std::vector<octomap::OcTreeKey> Keys(const VisibleSet& set) {
  std::vector<octomap::OcTreeKey> keys;
  for (const VisibleVoxel& v : set.voxels) keys.push_back(v.key);
  return keys;
}

class AgreementTest : public ::testing::TestWithParam<int> {  // raycast grid levels
 protected:
  RaycastOptions Options() const {
    RaycastOptions options;
    options.levels = GetParam();
    return options;
  }
};

TEST_P(AgreementTest, WithoutOccupiedVoxelsRaycastFindsExactlyTheExhaustiveSet) {
  // Nothing blocks, so both must return every voxel centre of the frustum inside the box: the
  // ray grid leaves no voxel out.
  map::SemanticOcTree tree = test::MakeRoom();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (tree.isNodeOccupied(*it)) it->setLogOdds(octomap::logodds(0.3));
  }
  const world::Aabb bounds = test::RoomBounds();
  const ViewModel model;
  const RaycastEvaluator raycast(tree, bounds, model, Options());
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> x(0, 6), z(0, 2.5), yaw(-3.2, 3.2);
  for (int i = 0; i < 12; ++i) {
    const View view{Eigen::Vector3d(x(rng), x(rng), z(rng)), yaw(rng)};
    const VisibleSet exhaustive = VisibleExhaustive(tree, bounds, model, view);
    const VisibleSet fast = raycast.Visible(view);
    EXPECT_GT(exhaustive.size(), 100U);
    EXPECT_EQ(Keys(fast), Keys(exhaustive)) << "view " << i;
  }
}

TEST_P(AgreementTest, SameBestViewOfRandomCandidateSets) {
  const map::SemanticOcTree tree = test::MakeRoom();
  const world::Aabb bounds = test::RoomBounds();
  const ViewModel model;
  const RaycastEvaluator raycast(tree, bounds, model, Options());
  std::mt19937 rng(3);
  constexpr int kSets = 20;
  constexpr int kCandidates = 10;
  int agree[kNumUtilities] = {};
  std::vector<double> volumetric_error;
  for (int set = 0; set < kSets; ++set) {
    std::vector<std::array<double, kNumUtilities>> slow, fast;
    for (const View& view : test::RandomFreeViews(tree, kCandidates, rng)) {
      slow.push_back(AllGains(VisibleExhaustive(tree, bounds, model, view), UtilityParams{},
                              tree.getResolution()));
      fast.push_back(AllGains(raycast.Visible(view), UtilityParams{}, tree.getResolution()));
      if (slow.back()[0] > 0.05) {
        volumetric_error.push_back(std::abs(fast.back()[0] - slow.back()[0]) / slow.back()[0]);
      }
    }
    for (size_t u = 0; u < kNumUtilities; ++u) {
      const auto best = [&](const auto& gains) {
        return std::max_element(gains.begin(), gains.end(),
                                [&](const auto& l, const auto& r) { return l[u] < r[u]; }) -
               gains.begin();
      };
      agree[u] += best(slow) == best(fast) ? 1 : 0;
    }
  }
  int total = 0;
  for (int u = 0; u < kNumUtilities; ++u) {
    EXPECT_GE(agree[u], kSets * 85 / 100) << UtilityName(static_cast<Utility>(u));
    total += agree[u];
  }
  EXPECT_GE(total, kSets * kNumUtilities * 95 / 100);
  std::nth_element(volumetric_error.begin(),
                   volumetric_error.begin() + static_cast<ptrdiff_t>(volumetric_error.size() / 2),
                   volumetric_error.end());
  EXPECT_LT(volumetric_error[volumetric_error.size() / 2], 0.01);  // median relative error
}

INSTANTIATE_TEST_SUITE_P(Levels, AgreementTest, ::testing::Values(1, 4),
                         [](const ::testing::TestParamInfo<int>& p) {
                           return "levels" + std::to_string(p.param);
                         });

}  // namespace
}  // namespace semexp::planner
