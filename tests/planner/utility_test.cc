// Utility names, parameters and their errors; entropy and the branch discount.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "pipeline/core/error.h"
#include "pipeline/planner/utility.h"
#include "pipeline/planner/visibility.h"

namespace semexp::planner {
namespace {

LabelSet Ade20k() {
  return LabelSet::Load(std::string(SEMEXP_SOURCE_DIR) + "/data/labels/ade20k150.csv");
}

// The UsageError `f` throws, or fails.
template <typename F>
UsageError UsageErrorOf(F&& f) {
  try {
    f();
  } catch (const UsageError& e) {
    return e;
  }
  ADD_FAILURE() << "no UsageError";
  return UsageError("", "");
}

TEST(ParseUtility, EveryNameRoundTrips) {
  for (int i = 0; i < kNumUtilities; ++i) {
    const auto u = static_cast<Utility>(i);
    EXPECT_EQ(ParseUtility(UtilityName(u)), u);
  }
  EXPECT_EQ(ParseUtility("svoi_person"), Utility::kSvoi);
  EXPECT_EQ(ParseUtility("volumetric"), Utility::kVolumetric);
  EXPECT_EQ(ParseUtility("unobserved_voxels"), Utility::kUnobservedVoxels);
  EXPECT_FALSE(ParseUtility("Volumetric"));
  EXPECT_FALSE(ParseUtility(""));
}

TEST(ParseUtility, UnknownNameIsAUsageErrorNamingTheOption) {
  const UsageError e = UsageErrorOf([] { UtilityFromName("entropy"); });
  EXPECT_EQ(e.field(), "--utility");
  EXPECT_NE(e.message().find("'entropy'"), std::string::npos);
  EXPECT_NE(e.message().find("svoi_person"), std::string::npos);  // lists the known names
  EXPECT_EQ(e.code(), ExitCode::kUsage);
  EXPECT_EQ(UsageErrorOf([] { MakeUtilityParams("entropy", {}, Ade20k()); }).field(), "--utility");
}

TEST(MakeUtilityParams, InterestClassesByName) {
  const LabelSet labels = Ade20k();
  UtilityParams p = MakeUtilityParams("svoi", {}, labels);
  EXPECT_TRUE(p.interest_labels.empty());  // S = every class
  EXPECT_DOUBLE_EQ(p.alpha, 0.3);
  EXPECT_DOUBLE_EQ(p.beta, 0.7);
  EXPECT_DOUBLE_EQ(p.confidence_threshold, 0.7);
  EXPECT_EQ(p.visits_threshold, 3);
  EXPECT_DOUBLE_EQ(p.lambda, 0);
  EXPECT_FALSE(p.seed_code);
  p = MakeUtilityParams("svoi_person", {}, labels);
  EXPECT_EQ(p.interest_labels, (std::vector<uint8_t>{13}));  // person = id 12
  p = MakeUtilityParams("svoi", {"chair", "person", "chair"}, labels);
  EXPECT_EQ(p.interest_labels, (std::vector<uint8_t>{13, 20}));  // sorted, deduplicated
}

TEST(MakeUtilityParams, UnknownClassIsAUsageErrorNamingTheOption) {
  const LabelSet labels = Ade20k();
  const UsageError e = UsageErrorOf([&] {
    MakeUtilityParams("svoi", {"person", "unicorn"}, labels);
  });
  EXPECT_EQ(e.field(), "--interest");
  EXPECT_NE(e.message().find("unknown class 'unicorn'"), std::string::npos);
  EXPECT_NE(e.message().find("ade20k150"), std::string::npos);
  EXPECT_EQ(UsageErrorOf([&] { MakeUtilityParams("svoi_person", {"chair"}, labels); }).field(),
            "--interest");
}

TEST(UtilityParams, CheckNamesTheOption) {
  UtilityParams p;
  EXPECT_NO_THROW(p.Check());
  p.alpha = -1;
  EXPECT_EQ(UsageErrorOf([&] { p.Check(); }).field(), "--alpha");
  p = UtilityParams{};
  p.beta = std::nan("");
  EXPECT_EQ(UsageErrorOf([&] { p.Check(); }).field(), "--beta");
  p = UtilityParams{};
  p.confidence_threshold = 1.5;
  EXPECT_EQ(UsageErrorOf([&] { p.Check(); }).field(), "--confidence-threshold");
  p = UtilityParams{};
  p.visits_threshold = -1;
  EXPECT_EQ(UsageErrorOf([&] { p.Check(); }).field(), "--visits-threshold");
  p = UtilityParams{};
  p.lambda = -0.5;
  EXPECT_EQ(UsageErrorOf([&] { p.Check(); }).field(), "--lambda");
  p = UtilityParams{};
  p.interest_labels = {0};
  EXPECT_EQ(UsageErrorOf([&] { p.Check(); }).field(), "--interest");
}

TEST(Entropy, NatsWithTheMaximumAtOneHalf) {
  EXPECT_DOUBLE_EQ(Entropy(0.5), std::numbers::ln2);
  EXPECT_EQ(Entropy(0), 0);
  EXPECT_EQ(Entropy(1), 0);
  EXPECT_NEAR(Entropy(0.4), 0.6730116670092565, 1e-15);
  EXPECT_DOUBLE_EQ(Entropy(0.12), Entropy(0.88));
}

TEST(DiscountedGain, ExponentialInThePathLength) {
  UtilityParams p;  // λ = 0: the authors' plain sum
  EXPECT_DOUBLE_EQ(DiscountedGain(2.0, 7.0, p), 2.0);
  p.lambda = 0.5;
  EXPECT_DOUBLE_EQ(DiscountedGain(2.0, 2.0, p), 2.0 * std::exp(-1.0));
}

}  // namespace
}  // namespace semexp::planner
