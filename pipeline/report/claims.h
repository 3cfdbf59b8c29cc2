#pragma once

// The paper's claims checked on a set of runs. Each claim becomes one difference per seed, signed
// so that a positive value is what the paper claims (svoi's coverage minus volumetric's, a
// coverage minus 85 %, ...); runs of two configurations are paired by seed (the same seed gives
// every configuration the same start and planner stream). Per claim: the mean difference with
// its 95 % interval (Student t), the two-sided sign-flip test of a zero mean, Holm's correction
// over all claims of the report, and a verdict.

#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/report/run_data.h"
#include "pipeline/report/stats.h"

namespace semexp::report {

enum class Verdict { kAgrees, kDisagrees, kCannotTell };

// "agrees", "disagrees", "cannot tell".
const char* VerdictName(Verdict verdict);

// How a claim is decided once its p-value is corrected (level 0.05).
enum class ClaimKind {
  kGreater,  // the difference is positive: agrees or disagrees when the test rejects a zero mean
  kEvery,    // "all objects": the difference (detected - all) is 0 in every seed, never positive;
             // agrees when it is 0 in every one of at least two seeds, disagrees when the test
             // rejects a zero mean
};

struct Finding {
  std::string claim;  // what the paper says
  std::string ours;   // what these runs show (means; what was missed)
  std::string unit;   // of the difference: "points", "objects", "iterations"
  ClaimKind kind = ClaimKind::kGreater;
  std::vector<int64_t> seeds;     // the seeds compared
  std::vector<double> per_seed;   // the differences, by seed
  Summary difference;             // their mean and 95 % half-width
  int holds = 0;                  // seeds on which the claim holds (d > 0; d = 0 for kEvery)
  double p = 1;                   // sign-flip test
  double p_holm = 1;              // Holm-adjusted over the report's claims
  Verdict verdict = Verdict::kCannotTell;
};

constexpr double kClaimLevel = 0.05;

// The claims these groups can check (configurations of the paper's setup, by name), tested and
// corrected; none without the named configurations.
std::vector<Finding> CheckClaims(const std::vector<Group>& groups);

// Sets p, p_holm and verdict of every finding from its per-seed differences (one family).
void DecideClaims(std::vector<Finding>& findings);

// "3 of 10 seeds": on how many seeds the claim holds.
std::string HoldsText(const Finding& f);
// findings.csv: claim,verdict,seeds,holds,difference,ci_low,ci_high,unit,p,p_holm,ours.
std::string FindingsCsv(const std::vector<Finding>& findings);
// findings.md: the same as a Markdown table.
std::string FindingsMarkdown(const std::vector<Finding>& findings);

// A count as an integer when it is one ("10 of 11"), else with one decimal ("10.6").
std::string FormatCount(double v);

}  // namespace semexp::report
