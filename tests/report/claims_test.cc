// The paper's claims on runs made up here: pairing by seed, the verdicts and their rules.
#include <gtest/gtest.h>

#include "pipeline/report/claims.h"

namespace semexp::report {
namespace {

// A run whose coverage grows linearly to `final_percent` over 10 iterations and which detects
// `detected` of 11 objects.
RunData MadeUpRun(const std::string& configuration, int64_t seed, double final_percent, int detected) {
  RunData r;
  r.configuration = configuration;
  r.utility = configuration;
  r.seed = seed;
  r.fusion = "max";
  for (int i = 0; i <= 10; ++i) {
    IterationRow row;
    row.iteration = i;
    row.coverage_bounds = final_percent / 100.0 * i / 10.0;
    r.iterations.push_back(row);
  }
  for (int o = 0; o < 11; ++o) {
    ObjectRow object;
    object.name = o == 10 ? "vase" : "object_" + std::to_string(o);
    object.detected = o < detected;
    r.objects.push_back(object);
  }
  return r;
}

const Finding& Named(const std::vector<Finding>& findings, const std::string& claim) {
  for (const Finding& f : findings) {
    if (f.claim == claim) return f;
  }
  throw std::runtime_error("no finding: " + claim);
}

TEST(Claims, PairedBySeedTestedAndCorrected) {
  std::vector<RunData> runs;
  for (int64_t seed = 1; seed <= 10; ++seed) {
    const double jitter = 0.1 * static_cast<double>(seed % 3);
    runs.push_back(MadeUpRun("volumetric", seed, 90 + jitter, 11));
    runs.push_back(MadeUpRun("svoi", seed, 80 + jitter, seed <= 4 ? 10 : 11));  // misses the vase
    runs.push_back(MadeUpRun("pure_entropy", seed, 90 + jitter + (seed % 2 == 0 ? 1 : -1), 11));
  }
  runs.push_back(MadeUpRun("pure_entropy", 11, 50, 11));  // no volumetric seed 11: not paired
  const std::vector<Group> groups = GroupRuns(runs);
  const std::vector<Finding> findings = CheckClaims(groups);

  const Finding& vol85 = Named(findings, "volumetric covers at least 85 % of the house");
  EXPECT_EQ(vol85.seeds.size(), 10U);
  EXPECT_NEAR(vol85.difference.mean, 5.1, 1e-9);  // jitter 0.1 x (1,2,0,1,2,0,1,2,0,1): 0.1
  EXPECT_DOUBLE_EQ(vol85.p, 2.0 / 1024);
  EXPECT_EQ(vol85.verdict, Verdict::kAgrees);

  const Finding& svoi85 = Named(findings, "svoi covers at least 85 % of the house");
  EXPECT_EQ(svoi85.verdict, Verdict::kDisagrees);

  // Paired: +1 and -1 alternate, so no direction; seed 11 has no partner.
  const Finding& pure = Named(findings, "pure_entropy covers less than volumetric");
  EXPECT_EQ(pure.seeds.size(), 10U);
  EXPECT_NEAR(pure.difference.mean, 0, 1e-9);
  EXPECT_EQ(pure.verdict, Verdict::kCannotTell);

  const Finding& vol_all = Named(findings, "volumetric detects all objects");
  EXPECT_EQ(vol_all.verdict, Verdict::kAgrees);  // every seed, the difference is 0
  EXPECT_EQ(vol_all.ours, "volumetric: 11 of 11 (10 seeds)");
  const Finding& svoi_all = Named(findings, "svoi detects all objects");
  EXPECT_NEAR(svoi_all.difference.mean, -0.4, 1e-9);
  EXPECT_DOUBLE_EQ(svoi_all.p, 2.0 / 16);  // four seeds of -1
  EXPECT_EQ(svoi_all.verdict, Verdict::kCannotTell);
  EXPECT_EQ(HoldsText(svoi_all), "6 of 10 seeds");
  EXPECT_EQ(pure.holds, 5);
  EXPECT_NE(svoi_all.ours.find("10.6 ± "), std::string::npos) << svoi_all.ours;
  EXPECT_NE(svoi_all.ours.find("vase (in 4 of 10 seeds)"), std::string::npos) << svoi_all.ours;

  // Holm: every adjusted p is at least its own and the family is monotone in the raw order.
  for (const Finding& f : findings) EXPECT_GE(f.p_holm, f.p) << f.claim;
  EXPECT_DOUBLE_EQ(vol85.p_holm, 2.0 / 1024 * static_cast<double>(findings.size()));
}

TEST(Claims, OneSeedCannotTellAndCountsPrintAsIntegers) {
  const std::vector<RunData> runs = {MadeUpRun("volumetric", 1, 95, 11),
                                     MadeUpRun("svv", 1, 90, 10)};
  const std::vector<Finding> findings = CheckClaims(GroupRuns(runs));
  for (const Finding& f : findings) EXPECT_EQ(f.verdict, Verdict::kCannotTell) << f.claim;
  const Finding& svv = Named(findings, "svv detects all objects");
  EXPECT_EQ(svv.ours.rfind("svv: 10 of 11; not detected: vase (", 0), 0U) << svv.ours;
  EXPECT_EQ(FormatCount(10), "10");
  EXPECT_EQ(FormatCount(10.6), "10.6");
}

}  // namespace
}  // namespace semexp::report
