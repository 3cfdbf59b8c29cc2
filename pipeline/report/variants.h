#pragma once

// Variants: a configuration whose runs recorded the same options as an earlier configuration's
// but for a few (an ablation's one changed factor, another fusion of the same flights, the
// authors'-code variant), compared with that baseline seed by seed. The options compared are the
// recorded explore and metrics options, less those that name a run rather than set it up (run
// directory, name, seed, threads, progress) and the utility, whose comparisons are Table 4's.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/report/run_data.h"
#include "pipeline/report/stats.h"

namespace semexp::report {

// "explore.carve-range" → "3": the run's recorded options that set the experiment up.
using Settings = std::map<std::string, std::string>;
Settings RecordedSettings(const RunData& run);

// The settings every run of `g` recorded. Throws Error naming a run's run.db and the option when
// the runs of one configuration recorded different settings.
Settings GroupSettings(const Group& g);

struct OptionChange {
  std::string option;    // "explore.carve-range"
  std::string value;     // the variant's
  std::string baseline;  // the baseline's ("" when the baseline did not record it)
};

// One metric of a variant: its value over seeds and its difference from the baseline, paired by
// seed, with the two-sided sign-flip test of a zero mean difference (not corrected: a variant
// table is exploratory).
struct VariantMetric {
  std::string name;  // "coverage_percent", ...
  Summary variant;
  Summary difference;  // variant - baseline, per paired seed
  double p = 1;
};

struct Variant {
  std::string label;     // Group::label
  std::string baseline;  // the baseline group's label
  std::vector<OptionChange> changes;
  int paired_seeds = 0;
  std::vector<VariantMetric> metrics;  // kVariantMetrics' order; empty ones have n = 0
};

// The metrics a variant table compares (final map): coverage of the paper's box (%), detected
// and sufficiently labelled objects, label accuracy (%), ECE and label flips per voxel.
extern const std::vector<std::string> kVariantMetrics;
// One of kVariantMetrics of a run's final map; nullopt when the run did not measure it.
std::optional<double> MetricOf(const RunData& run, const std::string& metric);

// Each group's variant against its baseline: `baseline` when given (a group label), else the
// earliest group that differs from it in the fewest compared options (at most kMaxChanges;
// differing in the utility disqualifies). A group is a variant when it differs from its
// baseline in at least one option and paired seeds exist. Throws Error naming run.db when the
// runs of one group recorded different settings, and UsageError naming --baseline when no group
// has that label.
constexpr size_t kMaxChanges = 3;
std::vector<Variant> FindVariants(const std::vector<Group>& groups, const std::string& baseline);

// Digits after the point a metric is shown with (3 for ECE and flips per voxel, else 1).
int MetricDecimals(const std::string& metric);
// "+2.1 ± 1.3 (p 0.250)": a metric's difference from the baseline with its interval and test.
std::string DifferenceText(const VariantMetric& m);

// "carve-range 3 (5)": the changes as a short text (the stage prefix dropped for explore).
std::string ChangesText(const Variant& v);

// variants.csv: variant,baseline,changes,seeds, then per metric NAME,NAME_ci95,NAME_diff,
// NAME_diff_ci95,NAME_p.
std::string VariantsCsv(const std::vector<Variant>& variants);
// variants.md: coverage, detected, sufficiently labelled, label accuracy and ECE, each as the
// variant's value and its difference from the baseline.
std::string VariantsMarkdown(const std::vector<Variant>& variants);

}  // namespace semexp::report
