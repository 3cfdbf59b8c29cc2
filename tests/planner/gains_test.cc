// Hand-computed visible sets and gains on tiny maps (0.5 m voxels), for both evaluators (the
// raycast one with one ray grid and with several).
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "pipeline/planner/utility.h"
#include "tests/planner/test_maps.h"

namespace semexp::planner {
namespace {

using test::Box;
using test::Centre;
using test::kRes;
using test::kRes3;
using test::Put;
using test::See;

constexpr double kLn2 = std::numbers::ln2;
constexpr double kH04 = 0.6730116670092565;  // H(0.4) = -0.4 ln 0.4 - 0.6 ln 0.6
constexpr double kH07 = 0.6108643020548935;  // H(0.7)
constexpr uint8_t kPerson = 13;              // ADE20K person (id 12) + 1
constexpr uint8_t kChair = 20;               // ADE20K chair (id 19) + 1

// A corridor one voxel wide along +x: only voxels 0..5 (centres x = 0.25 .. 2.75, y = z = 0.25)
// lie inside the exploration box, so a view from voxel 0 looking along +x sees along one line.
world::Aabb CorridorX() { return Box({0, 0.1, 0.1}, {3.0, 0.4, 0.4}); }
View FromVoxel0(double yaw = 0) { return View{Centre(0), yaw}; }

class GainsTest : public ::testing::TestWithParam<test::EvaluatorCase> {
 protected:
  VisibleSet Visible(const map::SemanticOcTree& tree, const world::Aabb& bounds, const View& view,
                     const ViewModel& model = ViewModel{}) const {
    return See(GetParam(), tree, bounds, model, view);
  }
};

// The view's own voxel 0 free (0.4); 1 free (0.4); 2, 3 unknown; 4 occupied (0.7) person,
// confidence 0.5, 1 visit; 5 unknown behind it.
map::SemanticOcTree Corridor() {
  map::SemanticOcTree tree(kRes);
  Put(tree, Centre(0), 0.4);
  Put(tree, Centre(1), 0.4);
  Put(tree, Centre(4), 0.7, kPerson, 0.5F, 1);
  return tree;
}

TEST_P(GainsTest, CorridorVisibleSetStopsAtTheFirstOccupiedVoxel) {
  const map::SemanticOcTree tree = Corridor();
  const VisibleSet visible = Visible(tree, CorridorX(), FromVoxel0());
  // Voxel 0 holds the view (no direction, not in the frustum); 5 is behind the occupant.
  ASSERT_EQ(visible.size(), 4U);
  const VoxelState expected_state[] = {VoxelState::kFree, VoxelState::kUnknown,
                                       VoxelState::kUnknown, VoxelState::kOccupied};
  // P_vis: Π (1 - P_occ) of the voxels before, the view's voxel included: 0.6, 0.6², ·0.5, ·0.5.
  const double expected_p_vis[] = {0.6, 0.36, 0.18, 0.09};
  for (int i = 0; i < 4; ++i) {
    const VisibleVoxel& v = visible.voxels[static_cast<size_t>(i)];
    EXPECT_EQ(v.key, tree.coordToKey(
                         octomap::point3d(static_cast<float>(Centre(i + 1).x()), 0.25F, 0.25F)));
    EXPECT_EQ(v.state, expected_state[i]) << i;
    EXPECT_NEAR(v.p_vis, expected_p_vis[i], 1e-6) << i;
  }
  EXPECT_EQ(visible.voxels[3].label, kPerson);
  EXPECT_FLOAT_EQ(visible.voxels[3].confidence, 0.5F);
  EXPECT_EQ(visible.voxels[3].visits, 1);
  EXPECT_NEAR(visible.voxels[3].p_occ, 0.7, 1e-6);
}

TEST_P(GainsTest, CorridorGainsOfEveryUtility) {
  const map::SemanticOcTree tree = Corridor();
  const VisibleSet visible = Visible(tree, CorridorX(), FromVoxel0());
  UtilityParams params;
  const auto g = AllGains(visible, params, kRes);
  const auto at = [&](Utility u) { return g[static_cast<size_t>(u)]; };
  // 4 visible: free 0.4, unknown, unknown, occupied 0.7 labelled (conf 0.5 < 0.7, 1 visit < 3).
  EXPECT_NEAR(at(Utility::kVolumetric), 2 * kRes3, 1e-9);                          // 0.25
  EXPECT_NEAR(at(Utility::kPureEntropy), (kH04 + 2 * kLn2 + kH07) * kRes3, 1e-7);  // 0.33377
  EXPECT_NEAR(at(Utility::kAverageEntropy), (kH04 + 2 * kLn2 + kH07) / 4 * kRes3, 1e-7);
  EXPECT_NEAR(at(Utility::kOcclusionAware),
              (0.6 * kH04 + 0.36 * kLn2 + 0.18 * kLn2 + 0.09 * kH07) * kRes3, 1e-7);  // 0.10414
  EXPECT_NEAR(at(Utility::kUnobservedVoxels), (0.36 + 0.18) * kRes3, 1e-7);           // 0.0675
  EXPECT_NEAR(at(Utility::kSvv), (0.3 * 2 + 0.7 * 1) * kRes3, 1e-9);                  // 0.1625
  EXPECT_NEAR(at(Utility::kSvoi), (0.3 * 2 + 0.7 * 1) * kRes3, 1e-9);                 // S = all
  for (int u = 0; u < kNumUtilities; ++u) {
    EXPECT_DOUBLE_EQ(Gain(static_cast<Utility>(u), visible, params, kRes),
                     g[static_cast<size_t>(u)]);
  }

  params.interest_labels = {kPerson};
  EXPECT_NEAR(Gain(Utility::kSvoi, visible, params, kRes), 1.3 * kRes3, 1e-9);
  params.interest_labels = {kChair};  // the occupant is no chair: only the unknown term
  EXPECT_NEAR(Gain(Utility::kSvoi, visible, params, kRes), 0.6 * kRes3, 1e-9);
  params.interest_labels = {kChair, kPerson};
  EXPECT_NEAR(Gain(Utility::kSvoi, visible, params, kRes), 1.3 * kRes3, 1e-9);
  // --interest-rb-swap: only the recognisable labels can match S.
  params.matchable_labels = {kChair};  // the person is in S but cannot be recognised
  EXPECT_NEAR(Gain(Utility::kSvoi, visible, params, kRes), 0.6 * kRes3, 1e-9);
  params.interest_labels = {};  // S = all, still only chairs recognisable
  EXPECT_NEAR(Gain(Utility::kSvoi, visible, params, kRes), 0.6 * kRes3, 1e-9);
  params.matchable_labels = {kPerson};
  EXPECT_NEAR(Gain(Utility::kSvoi, visible, params, kRes), 1.3 * kRes3, 1e-9);

  params = UtilityParams{};
  params.alpha = 1;
  params.beta = 2;
  EXPECT_NEAR(Gain(Utility::kSvv, visible, params, kRes), (2 + 2) * kRes3, 1e-9);
}

TEST_P(GainsTest, CorridorGainsOfTheSeedCodeVariants) {
  const map::SemanticOcTree tree = Corridor();
  const VisibleSet visible = Visible(tree, CorridorX(), FromVoxel0());
  UtilityParams params;
  params.seed_code = true;
  const auto g = AllGains(visible, params, kRes);
  const auto at = [&](Utility u) { return g[static_cast<size_t>(u)]; };
  // Unchanged: volumetric, pure and average entropy.
  EXPECT_NEAR(at(Utility::kVolumetric), 2 * kRes3, 1e-9);
  EXPECT_NEAR(at(Utility::kPureEntropy), (kH04 + 2 * kLn2 + kH07) * kRes3, 1e-7);
  EXPECT_NEAR(at(Utility::kAverageEntropy), (kH04 + 2 * kLn2 + kH07) / 4 * kRes3, 1e-7);
  // Occlusion aware with H at p = 0.5: Σ P_vis · ln 2 = 1.23 ln 2.
  EXPECT_NEAR(at(Utility::kOcclusionAware), (0.6 + 0.36 + 0.18 + 0.09) * kLn2 * kRes3, 1e-7);
  // Unobserved voxels × ln 2.
  EXPECT_NEAR(at(Utility::kUnobservedVoxels), (0.36 + 0.18) * kLn2 * kRes3, 1e-7);
  // SVV and SVOI divided by the 4 visible voxels.
  EXPECT_NEAR(at(Utility::kSvv), 1.3 / 4 * kRes3, 1e-9);  // 0.040625
  EXPECT_NEAR(at(Utility::kSvoi), 1.3 / 4 * kRes3, 1e-9);
}

TEST_P(GainsTest, OneOccluderHidesEverythingBehindIt) {
  map::SemanticOcTree tree(kRes);
  Put(tree, Centre(0), 0.4);
  Put(tree, Centre(1), 0.7);  // unlabelled occupant right in front
  Put(tree, Centre(3), 0.7, kPerson, 0.1F, 0);
  const VisibleSet visible = Visible(tree, CorridorX(), FromVoxel0());
  ASSERT_EQ(visible.size(), 1U);
  EXPECT_EQ(visible.voxels[0].state, VoxelState::kOccupied);
  EXPECT_NEAR(visible.voxels[0].p_vis, 0.6, 1e-6);
  UtilityParams params;
  auto g = AllGains(visible, params, kRes);
  EXPECT_EQ(g[static_cast<size_t>(Utility::kVolumetric)], 0);
  EXPECT_NEAR(g[static_cast<size_t>(Utility::kPureEntropy)], kH07 * kRes3, 1e-7);
  EXPECT_NEAR(g[static_cast<size_t>(Utility::kAverageEntropy)], kH07 * kRes3, 1e-7);
  EXPECT_NEAR(g[static_cast<size_t>(Utility::kOcclusionAware)], 0.6 * kH07 * kRes3, 1e-7);
  EXPECT_EQ(g[static_cast<size_t>(Utility::kUnobservedVoxels)], 0);
  EXPECT_EQ(g[static_cast<size_t>(Utility::kSvv)], 0);  // unlabelled; the person is hidden
  EXPECT_EQ(g[static_cast<size_t>(Utility::kSvoi)], 0);
  params.seed_code = true;
  g = AllGains(visible, params, kRes);
  EXPECT_NEAR(g[static_cast<size_t>(Utility::kOcclusionAware)], 0.6 * kLn2 * kRes3, 1e-7);
  EXPECT_EQ(g[static_cast<size_t>(Utility::kSvv)], 0);
}

TEST_P(GainsTest, UnknownAndFreeNeverBlock) {
  map::SemanticOcTree tree(kRes);  // all unknown but voxel 3, free
  Put(tree, Centre(3), 0.2);
  const VisibleSet visible = Visible(tree, CorridorX(), FromVoxel0());
  ASSERT_EQ(visible.size(), 5U);                                  // voxels 1..5
  const double expected_p_vis[] = {0.5, 0.25, 0.125, 0.1, 0.05};  // 0.125 · 0.8 at voxel 4
  for (size_t i = 0; i < 5; ++i) EXPECT_NEAR(visible.voxels[i].p_vis, expected_p_vis[i], 1e-6);
  UtilityParams params;
  EXPECT_NEAR(Gain(Utility::kVolumetric, visible, params, kRes), 4 * kRes3, 1e-9);
  EXPECT_NEAR(Gain(Utility::kUnobservedVoxels, visible, params, kRes),
              (0.5 + 0.25 + 0.1 + 0.05) * kRes3, 1e-7);
  EXPECT_NEAR(Gain(Utility::kSvv, visible, params, kRes), 0.3 * 4 * kRes3, 1e-9);
}

// The semantic terms of one visible occupant at voxel 2 (behind unknown voxel 1).
struct Occupant {
  double p_occ;
  uint8_t label;
  float confidence;
  uint16_t visits;
  int svv_counts;   // 1 when SVV's β term counts it
  int svoi_counts;  // 1 when SVOI's (S = all) β term counts it
};

TEST_P(GainsTest, LowConfidenceAndVisitThresholds) {
  const Occupant cases[] = {
      {0.7, kChair, 0.69F, 2, 1, 1},  // below both thresholds
      {0.7, kChair, 0.70F, 3, 0, 0},  // at the thresholds: not below
      {0.7, kChair, 0.90F, 0, 0, 1},  // confident but never visited
      {0.7, kChair, 0.20F, 7, 1, 0},  // visited often, unsure
      {0.7, 0, 0.10F, 0, 0, 0},       // occupied but unlabelled
      {0.4, kChair, 0.10F, 0, 0, 0},  // labelled but free (carved since)
  };
  for (const Occupant& c : cases) {
    map::SemanticOcTree tree(kRes);
    Put(tree, Centre(0), 0.4);
    Put(tree, Centre(2), c.p_occ, c.label, c.confidence, c.visits);
    Put(tree, Centre(3), 0.7);  // a wall closes the corridor
    const VisibleSet visible = Visible(tree, CorridorX(), FromVoxel0());
    const bool free = c.p_occ < 0.5;
    // Visible: 1 (unknown), 2, and 3 when 2 is free; unknown count 1.
    ASSERT_EQ(visible.size(), free ? 3U : 2U);
    UtilityParams params;
    EXPECT_NEAR(Gain(Utility::kSvv, visible, params, kRes), (0.3 + 0.7 * c.svv_counts) * kRes3,
                1e-9)
        << c.confidence;
    EXPECT_NEAR(Gain(Utility::kSvoi, visible, params, kRes), (0.3 + 0.7 * c.svoi_counts) * kRes3,
                1e-9)
        << c.visits;
    params.seed_code = true;
    EXPECT_NEAR(Gain(Utility::kSvv, visible, params, kRes),
                (0.3 + 0.7 * c.svv_counts) / static_cast<double>(visible.size()) * kRes3, 1e-9);
  }
}

TEST_P(GainsTest, NothingVisibleGivesZeroEverywhereWithoutDividingByZero) {
  const map::SemanticOcTree tree = Corridor();
  for (const View& view : {FromVoxel0(std::numbers::pi),              // looking away
                           View{Centre(2, 3), 0},                     // outside the box
                           View{Centre(0), std::numbers::pi / 2}}) {  // looking sideways
    const VisibleSet visible = Visible(tree, CorridorX(), view);
    EXPECT_EQ(visible.size(), 0U);
    for (bool seed : {false, true}) {
      UtilityParams params;
      params.seed_code = seed;
      for (double g : AllGains(visible, params, kRes)) EXPECT_EQ(g, 0);
    }
  }
}

TEST_P(GainsTest, RangeCutsAtTheVoxelCentre) {
  const map::SemanticOcTree tree = Corridor();
  ViewModel model;
  model.range = 1.3;  // centres of voxels 1, 2 at 0.5, 1.0 m; voxel 3 at 1.5 m is out
  const VisibleSet visible = Visible(tree, CorridorX(), FromVoxel0(), model);
  ASSERT_EQ(visible.size(), 2U);
  EXPECT_NEAR(Gain(Utility::kVolumetric, visible, UtilityParams{}, kRes), 1 * kRes3, 1e-9);
}

TEST_P(GainsTest, YawTurnsTheCameraAboutWorldZ) {
  // The corridor of Corridor() turned to run along +y, seen with yaw = 90°.
  map::SemanticOcTree tree(kRes);
  Put(tree, Centre(0, 0), 0.4);
  Put(tree, Centre(0, 1), 0.4);
  Put(tree, Centre(0, 4), 0.7, kPerson, 0.5F, 1);
  const world::Aabb bounds = Box({0.1, 0, 0.1}, {0.4, 3.0, 0.4});
  const VisibleSet visible = Visible(tree, bounds, View{Centre(0), std::numbers::pi / 2});
  ASSERT_EQ(visible.size(), 4U);
  EXPECT_NEAR(visible.voxels[3].p_vis, 0.09, 1e-6);
  EXPECT_NEAR(Gain(Utility::kOcclusionAware, visible, UtilityParams{}, kRes),
              (0.6 * kH04 + 0.54 * kLn2 + 0.09 * kH07) * kRes3, 1e-7);
  EXPECT_EQ(Visible(tree, bounds, View{Centre(0), 0}).size(), 0U);  // along x: nothing
}

TEST_P(GainsTest, FrustumAndRangeOnASlabOfUnknownVoxels) {
  // One layer of voxels (z row 0) around the view at voxel (0, 0, 0), nothing known, so every
  // centre in the frustum is visible. HFOV 100° (|j| <= 1.19 i), range 2.1 m = 4.2 voxels
  // (i² + j² <= 17.64): i = 1: j = -1..1 (3); i = 2: -2..2 (5); i = 3: -2..2 (5); i = 4: -1..1 (3).
  map::SemanticOcTree tree(kRes);
  ViewModel model;
  model.hfov_deg = 100;
  model.range = 2.1;
  const world::Aabb slab = Box({-3, -3, 0.1}, {3, 3, 0.4});
  VisibleSet visible = Visible(tree, slab, View{Centre(0), 0}, model);
  EXPECT_EQ(visible.size(), 16U);
  // Vertical: a slab in the x-z plane, VFOV 45° (|k| <= 0.414 i): i = 1, 2: k = 0; i = 3, 4:
  // k = -1..1 (9 + 1, 16 + 1 <= 17.64).
  const world::Aabb wall = Box({-3, 0.1, -3}, {3, 0.4, 3});
  visible = Visible(tree, wall, View{Centre(0), 0}, model);
  EXPECT_EQ(visible.size(), 8U);
  // Turned by yaw = 180° the view sees the mirror image: the same count.
  EXPECT_EQ(Visible(tree, slab, View{Centre(0), std::numbers::pi}, model).size(), 16U);
}

TEST_P(GainsTest, PlaneMarginShrinksTheFrustum) {
  map::SemanticOcTree tree(kRes);
  ViewModel model;
  model.hfov_deg = 100;
  model.range = 2.1;
  model.plane_margin = 0.70711 * kRes;  // the authors' margin
  const world::Aabb slab = Box({-3, -3, 0.1}, {3, 3, 0.4});
  // In voxel units the margin is 0.707. Side planes: i sin 50° - |j| cos 50° = 0.766 i - 0.643 |j|
  // >= 0.707; top and bottom (z = 0): i sin 22.5° = 0.383 i >= 0.707, so i >= 2. i = 2: |j| <= 1
  // (3); i = 3: |j| <= 2 (5); i = 4: the range leaves |j| <= 1 (3).
  EXPECT_EQ(Visible(tree, slab, View{Centre(0), 0}, model).size(), 11U);
}

INSTANTIATE_TEST_SUITE_P(Evaluators, GainsTest, ::testing::ValuesIn(test::kEvaluatorCases),
                         [](const ::testing::TestParamInfo<test::EvaluatorCase>& p) {
                           return std::string(p.param.name);
                         });

}  // namespace
}  // namespace semexp::planner
