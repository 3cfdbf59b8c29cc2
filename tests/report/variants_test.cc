// Variants against their baselines, sweep points and the detection threshold, on runs made up
// here: which configuration is whose baseline, the paired differences, and the refusals.
#include <gtest/gtest.h>

#include "pipeline/core/error.h"
#include "pipeline/report/sweep_figures.h"
#include "pipeline/report/variants.h"

namespace semexp::report {
namespace {

// A run of `name` recording explore `options` (JSON object text, merged into the common ones),
// with final coverage `percent` and objects with these class voxel counts.
RunData MadeUpRun(const std::string& name, int64_t seed, const std::string& options,
                  double percent, const std::vector<int64_t>& with_class = {5, 5}) {
  RunData r;
  r.dir = "runs/" + name + "/seed_" + std::to_string(seed);
  r.configuration = name;
  r.utility = name.rfind("svoi", 0) == 0 ? "svoi" : "pure_entropy";
  r.seed = seed;
  r.fusion = "max";
  StageRow explore;
  explore.stage = "explore";
  explore.options_json = R"({"run":")" + r.dir.string() + R"(","seed":")" +
                         std::to_string(seed) + R"(","name":")" + name + R"(","utility":")" +
                         r.utility + R"(","threads":"2",)" + options + "}";
  r.stages.push_back(explore);
  IterationRow last;
  last.iteration = 10;
  last.coverage_bounds = percent / 100;
  r.iterations.push_back(last);
  for (int64_t n : with_class) {
    ObjectRow o;
    o.occupied_with_class = n;
    o.detected = n >= 3;
    r.objects.push_back(o);
  }
  return r;
}

TEST(Variants, EachAgainstItsClosestEarlierConfigurationPairedBySeed) {
  std::vector<RunData> runs;
  const double base[] = {50, 60, 70};
  const double carved[] = {55, 70, 75};
  for (int64_t s = 1; s <= 3; ++s) {
    runs.push_back(MadeUpRun("pure_entropy", s, R"("carve-range":"5","lambda":"0")", base[s - 1]));
    runs.push_back(MadeUpRun("carve_3m", s, R"("carve-range":"3","lambda":"0")", carved[s - 1]));
    runs.push_back(MadeUpRun("both", s, R"("carve-range":"3","lambda":"0.5")", 40));
    runs.push_back(MadeUpRun("svoi", s, R"("carve-range":"5","lambda":"0")", 90));  // other utility
  }
  runs.push_back(MadeUpRun("carve_3m", 4, R"("carve-range":"3","lambda":"0")", 99));  // unpaired
  const std::vector<Group> groups = GroupRuns(runs);
  const std::vector<Variant> variants = FindVariants(groups, "");
  ASSERT_EQ(variants.size(), 2U);
  EXPECT_EQ(variants[0].label, "carve_3m");
  EXPECT_EQ(variants[0].baseline, "pure_entropy");
  EXPECT_EQ(ChangesText(variants[0]), "carve-range 3 (5)");
  EXPECT_EQ(variants[0].paired_seeds, 3);
  const VariantMetric& coverage = variants[0].metrics[0];
  EXPECT_EQ(coverage.name, "coverage_percent");
  EXPECT_EQ(coverage.variant.n, 4);                           // every run of the variant
  EXPECT_NEAR(coverage.difference.mean, 20.0 / 3, 1e-9);      // 5, 10, 5: paired seeds only
  EXPECT_DOUBLE_EQ(coverage.p, 2.0 / 8);                      // all three positive
  EXPECT_EQ(DifferenceText(coverage).substr(0, 5), "+6.7 ");
  // "both" differs from carve_3m in one option, from pure_entropy in two: the closer one.
  EXPECT_EQ(variants[1].label, "both");
  EXPECT_EQ(variants[1].baseline, "carve_3m");
  EXPECT_EQ(ChangesText(variants[1]), "lambda 0.5 (0)");
  EXPECT_EQ(variants[1].metrics[5].variant.n, 0);  // no voxel history: no flips

  // A named baseline: every configuration of its utility against it.
  const std::vector<Variant> fixed = FindVariants(groups, "pure_entropy");
  ASSERT_EQ(fixed.size(), 2U);
  EXPECT_EQ(fixed[1].baseline, "pure_entropy");
  EXPECT_EQ(ChangesText(fixed[1]), "carve-range 3 (5), lambda 0.5 (0)");
  EXPECT_THROW(FindVariants(groups, "volumetric"), UsageError);

  const std::string csv = VariantsCsv(variants);
  EXPECT_EQ(csv.substr(0, 138),
            "variant,baseline,changes,seeds,coverage_percent,coverage_percent_ci95,"
            "coverage_percent_diff,coverage_percent_diff_ci95,coverage_percent_p,");
  EXPECT_NE(csv.find("\ncarve_3m,pure_entropy,carve-range 3 (5),3,"), std::string::npos) << csv;
}

TEST(Variants, RunsOfOneConfigurationMustRecordTheSameSettings) {
  std::vector<RunData> runs = {MadeUpRun("a", 1, R"("carve-range":"5")", 50),
                               MadeUpRun("a", 2, R"("carve-range":"3")", 50)};
  const std::vector<Group> groups = GroupRuns(runs);
  try {
    FindVariants(groups, "");
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("runs/a/seed_2/run.db: explore.carve-range: recorded 3"),
              std::string::npos)
        << e.what();
  }
}

TEST(Sweep, PointsAscendByTheRecordedValueAndMustBeNumbers) {
  std::vector<RunData> runs = {MadeUpRun("svoi_a07", 1, R"("alpha":"0.7")", 80),
                               MadeUpRun("svoi_a00", 1, R"("alpha":"0")", 70),
                               MadeUpRun("svoi_a03", 1, R"("alpha":"0.3")", 90)};
  const std::vector<Group> groups = GroupRuns(runs);
  const std::vector<SweepPoint> points = SweepPoints(groups, "explore.alpha");
  ASSERT_EQ(points.size(), 3U);
  EXPECT_EQ(points[0].value, 0);
  EXPECT_EQ(points[1].group->label, "svoi_a03");
  EXPECT_EQ(points[2].value, 0.7);
  EXPECT_THROW(SweepPoints(groups, "explore.beta"), Error);
  std::vector<RunData> bad = {MadeUpRun("svoi", 1, R"("alpha":"high")", 80)};
  EXPECT_THROW(SweepPoints(GroupRuns(bad), "explore.alpha"), Error);
}

TEST(Detection, ObjectsCountedAgainAtEachThreshold) {
  std::vector<RunData> runs = {MadeUpRun("a", 1, "\"x\":\"1\"", 50, {0, 1, 3, 7}),
                               MadeUpRun("a", 2, "\"x\":\"1\"", 50, {2, 2, 10, 10})};
  const std::vector<DetectionRow> rows = DetectionAtThresholds(GroupRuns(runs));
  ASSERT_EQ(rows.size(), 1U);
  ASSERT_EQ(rows[0].detected.size(), static_cast<size_t>(kDetectionThresholds));
  EXPECT_DOUBLE_EQ(rows[0].detected[0].mean, 3.5);  // 3 and 4 objects with >= 1 voxel
  EXPECT_DOUBLE_EQ(rows[0].detected[2].mean, 2.0);  // Table 4's threshold: 2 and 2
  EXPECT_DOUBLE_EQ(rows[0].detected[4].mean, 1.5);  // 1 and 2
  EXPECT_DOUBLE_EQ(rows[0].detected[9].mean, 1.0);  // 0 and 2
  EXPECT_NE(DetectionCsv(rows).find("\na,3,2.00,0.00,2\n"), std::string::npos) << DetectionCsv(rows);
}

}  // namespace
}  // namespace semexp::report
