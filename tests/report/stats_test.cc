// The report's statistics: intervals, the paired sign-flip test and Holm's correction.
#include <gtest/gtest.h>

#include <cmath>

#include "pipeline/report/stats.h"

namespace semexp::report {
namespace {

TEST(Stats, SummaryIsTheMeanAndTheStudentInterval) {
  const Summary s = Summarize({1, 2, 3, 4});
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  // sd = sqrt(5/3), t(3) = 3.1824
  EXPECT_NEAR(s.half_width, 3.1824 * std::sqrt(5.0 / 3.0) / 2, 1e-9);
  EXPECT_EQ(Summarize({7}).half_width, 0);
}

TEST(Stats, SignFlipCountsTheAssignmentsAtLeastAsExtreme) {
  // {1, 2, 3}: of the 8 sign patterns only +++ and --- reach |sum| 6.
  EXPECT_DOUBLE_EQ(SignFlipPValue({1, 2, 3}), 2.0 / 8);
  // {3, -1, 2}: |sum| 4 is reached by +-+, -+-, +++ (6), --- (6): 4 of 8.
  EXPECT_DOUBLE_EQ(SignFlipPValue({3, -1, 2}), 4.0 / 8);
  // Ten seeds all the same way: the smallest two-sided p of ten, 2 / 1024.
  EXPECT_DOUBLE_EQ(SignFlipPValue(std::vector<double>(10, 0.5)), 2.0 / 1024);
  // Zeros carry no sign: {0, 0, 1, 2, 3} is {1, 2, 3}.
  EXPECT_DOUBLE_EQ(SignFlipPValue({0, 1, 0, 2, 3}), 2.0 / 8);
  EXPECT_DOUBLE_EQ(SignFlipPValue({0, 0}), 1.0);
  EXPECT_DOUBLE_EQ(SignFlipPValue({}), 1.0);
  EXPECT_DOUBLE_EQ(SignFlipPValue({1, -1}), 1.0);
  // Beyond 20 differences the normal approximation: 25 ones, z = 25 / 5.
  EXPECT_NEAR(SignFlipPValue(std::vector<double>(25, 1.0)), std::erfc(5 / std::sqrt(2.0)), 1e-15);
}

TEST(Stats, HolmScalesBySortedRankAndKeepsTheOrderMonotone) {
  const std::vector<double> adjusted = HolmAdjust({0.01, 0.04, 0.03});
  ASSERT_EQ(adjusted.size(), 3U);
  EXPECT_DOUBLE_EQ(adjusted[0], 0.03);  // 3 x 0.01
  EXPECT_DOUBLE_EQ(adjusted[2], 0.06);  // 2 x 0.03
  EXPECT_DOUBLE_EQ(adjusted[1], 0.06);  // 1 x 0.04, raised to the step before
  EXPECT_EQ(HolmAdjust({0.6, 0.5}), (std::vector<double>{1.0, 1.0}));
  EXPECT_TRUE(HolmAdjust({}).empty());
}

}  // namespace
}  // namespace semexp::report
