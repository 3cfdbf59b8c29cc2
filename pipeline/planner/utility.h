#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/core/labels.h"
#include "pipeline/planner/view.h"

namespace semexp::planner {

// The utilities (formulas in schemas/utilities.md). The order is the column order
// of AllGains().
enum class Utility {
  kVolumetric,
  kPureEntropy,
  kAverageEntropy,
  kOcclusionAware,
  kUnobservedVoxels,
  kSvv,
  kSvoi,
};
inline constexpr int kNumUtilities = 7;

// "volumetric", "pure_entropy", ..., "svoi"; "svoi_person" also parses as kSvoi (its interest
// set comes from MakeUtilityParams).
std::optional<Utility> ParseUtility(const std::string& name);
// As ParseUtility, throwing UsageError("--utility", ...) listing the known names.
Utility UtilityFromName(const std::string& name);
const char* UtilityName(Utility utility);  // the canonical name; kSvoi → "svoi"

// Utility parameters (defaults = the paper and the authors' configuration).
struct UtilityParams {
  double alpha = 0.3;                    // weight of the visible unknown voxels (SVV, SVOI)
  double beta = 0.7;                     // weight of the semantic voxels (SVV, SVOI)
  double confidence_threshold = 0.7;     // SVV counts labelled occupied voxels below this
  int visits_threshold = 3;              // SVOI counts interest voxels visited fewer times
  std::vector<uint8_t> interest_labels;  // SVOI's S as voxel labels (class id + 1), sorted;
                                         // empty = every labelled voxel
  // Labels SVOI's interest test can recognise at all: empty = every label; the authors' code
  // stored semantic colours with red and blue swapped, so only sofa and vase matched
  // (--interest-rb-swap).
  std::vector<uint8_t> matchable_labels;
  double lambda = 0;       // branch discount exp(-λ·path length); 0 as the authors ran it
  bool seed_code = false;  // compat seed-code: the authors' formulas (see schemas/utilities.md)

  void Check() const;  // throws UsageError naming the option
};

// Parameters for `utility_name` with the interest classes given by name (SVOI's S); svoi_person
// sets S = {person}. Throws UsageError("--utility", ...) for an unknown utility and
// UsageError("--interest", "unknown class 'x' ...") for a class the label set lacks.
UtilityParams MakeUtilityParams(const std::string& utility_name,
                                const std::vector<std::string>& interest_class_names,
                                const LabelSet& labels);

// Shannon entropy in nats of an occupancy probability; H(0.5) = ln 2.
double Entropy(double p);

// The gain of one view (m³: voxel counts × resolution³).
double Gain(Utility utility, const VisibleSet& visible, const UtilityParams& params,
            double resolution);
// Every utility's gain of one view at once, indexed by Utility (counterfactual replay).
std::array<double, kNumUtilities> AllGains(const VisibleSet& visible, const UtilityParams& params,
                                           double resolution);

// A node's gain discounted by the length of the path to it: gain · exp(-λ · path_length).
double DiscountedGain(double gain, double path_length, const UtilityParams& params);

}  // namespace semexp::planner
