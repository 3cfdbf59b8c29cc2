#include "pipeline/planner/utility.h"

#include <algorithm>
#include <bitset>
#include <cmath>
#include <numbers>

#include "pipeline/core/error.h"

namespace semexp::planner {
namespace {

constexpr std::array<const char*, kNumUtilities> kNames = {
    "volumetric", "pure_entropy", "average_entropy", "occlusion_aware", "unobserved_voxels",
    "svv",        "svoi"};

std::string KnownNames() {
  std::string list;
  for (const char* name : kNames) list += std::string(name) + ", ";
  return list + "svoi_person";
}

// The per-view sums every utility is a function of (one pass over the visible set).
struct Sums {
  double visible = 0;         // |visible|
  double unknown = 0;         // Σ 1[unknown]
  double entropy = 0;         // Σ H
  double vis_entropy = 0;     // Σ P_vis · H
  double vis = 0;             // Σ P_vis (seed-code occlusion_aware: H fixed at ln 2)
  double vis_unknown = 0;     // Σ P_vis · 1[unknown]
  double low_confidence = 0;  // Σ 1[labelled, occupied, conf < threshold]
  double under_visited = 0;   // Σ 1[occupied, label ∈ S, visits < threshold]
};

Sums Accumulate(const VisibleSet& visible, const UtilityParams& params) {
  std::bitset<256> interest;
  for (uint8_t label : params.interest_labels) interest.set(label);
  const bool any_label = params.interest_labels.empty();
  std::bitset<256> matchable;
  for (uint8_t label : params.matchable_labels) matchable.set(label);
  const bool any_matchable = params.matchable_labels.empty();
  // Confidences are stored as float: compare in float, so that a stored 0.7 is not below 0.7.
  const auto threshold = static_cast<float>(params.confidence_threshold);
  const double ln2 = std::numbers::ln2;
  Sums s;
  for (const VisibleVoxel& v : visible.voxels) {
    s.visible += 1;
    s.vis += v.p_vis;
    if (v.state == VoxelState::kUnknown) {
      s.unknown += 1;
      s.entropy += ln2;
      s.vis_entropy += v.p_vis * ln2;
      s.vis_unknown += v.p_vis;
      continue;
    }
    const double h = Entropy(v.p_occ);
    s.entropy += h;
    s.vis_entropy += v.p_vis * h;
    if (v.state != VoxelState::kOccupied || v.label == 0) continue;
    if (v.confidence < threshold) s.low_confidence += 1;
    if ((any_label || interest.test(v.label)) && (any_matchable || matchable.test(v.label)) &&
        v.visits < params.visits_threshold) {
      s.under_visited += 1;
    }
  }
  return s;
}

double FromSums(Utility utility, const Sums& s, const UtilityParams& params, double res3) {
  const double ln2 = std::numbers::ln2;
  // The authors divided without a guard (0/0 with nothing visible); we return 0.
  const auto per_visible = [&](double x) { return s.visible > 0 ? x / s.visible : 0.0; };
  switch (utility) {
    case Utility::kVolumetric:
      return s.unknown * res3;
    case Utility::kPureEntropy:
      return s.entropy * res3;
    case Utility::kAverageEntropy:
      return per_visible(s.entropy) * res3;
    case Utility::kOcclusionAware:
      return (params.seed_code ? s.vis * ln2 : s.vis_entropy) * res3;
    case Utility::kUnobservedVoxels:
      return (params.seed_code ? s.vis_unknown * ln2 : s.vis_unknown) * res3;
    case Utility::kSvv: {
      const double g = params.alpha * s.unknown + params.beta * s.low_confidence;
      return (params.seed_code ? per_visible(g) : g) * res3;
    }
    case Utility::kSvoi: {
      const double g = params.alpha * s.unknown + params.beta * s.under_visited;
      return (params.seed_code ? per_visible(g) : g) * res3;
    }
  }
  return 0;
}

}  // namespace

std::optional<Utility> ParseUtility(const std::string& name) {
  for (int i = 0; i < kNumUtilities; ++i) {
    if (name == kNames[static_cast<size_t>(i)]) return static_cast<Utility>(i);
  }
  if (name == "svoi_person") return Utility::kSvoi;
  return std::nullopt;
}

Utility UtilityFromName(const std::string& name) {
  const std::optional<Utility> utility = ParseUtility(name);
  if (!utility) {
    throw UsageError("--utility",
                     "unknown utility '" + name + "'; expected one of " + KnownNames());
  }
  return *utility;
}

const char* UtilityName(Utility utility) { return kNames[static_cast<size_t>(utility)]; }

void UtilityParams::Check() const {
  if (!(alpha >= 0 && std::isfinite(alpha))) throw UsageError("--alpha", "expected >= 0");
  if (!(beta >= 0 && std::isfinite(beta))) throw UsageError("--beta", "expected >= 0");
  if (!(confidence_threshold >= 0 && confidence_threshold <= 1)) {
    throw UsageError("--confidence-threshold", "expected [0, 1]");
  }
  if (visits_threshold < 0) throw UsageError("--visits-threshold", "expected >= 0");
  if (!(lambda >= 0 && std::isfinite(lambda))) throw UsageError("--lambda", "expected >= 0");
  for (uint8_t label : interest_labels) {
    if (label == 0) throw UsageError("--interest", "label 0 means unlabelled, not a class");
  }
}

UtilityParams MakeUtilityParams(const std::string& utility_name,
                                const std::vector<std::string>& interest_class_names,
                                const LabelSet& labels) {
  UtilityFromName(utility_name);
  UtilityParams params;
  std::vector<std::string> names = interest_class_names;
  if (utility_name == "svoi_person") {
    if (!names.empty()) {
      throw UsageError("--interest",
                       "svoi_person fixes the interest classes to {person}; use svoi with "
                       "--interest instead");
    }
    if (!labels.Find("person")) {
      throw UsageError("--utility", "svoi_person needs class 'person', which label set '" +
                                        labels.name() + "' lacks");
    }
    names = {"person"};
  }
  for (const std::string& name : names) {
    const std::optional<int> id = labels.Find(name);
    if (!id || *id > 254) {
      throw UsageError("--interest",
                       "unknown class '" + name + "' in label set '" + labels.name() + "'");
    }
    params.interest_labels.push_back(static_cast<uint8_t>(*id + 1));
  }
  std::sort(params.interest_labels.begin(), params.interest_labels.end());
  params.interest_labels.erase(
      std::unique(params.interest_labels.begin(), params.interest_labels.end()),
      params.interest_labels.end());
  return params;
}

double Entropy(double p) {
  if (p <= 0 || p >= 1) return 0;
  return -p * std::log(p) - (1 - p) * std::log(1 - p);
}

double Gain(Utility utility, const VisibleSet& visible, const UtilityParams& params,
            double resolution) {
  return FromSums(utility, Accumulate(visible, params), params,
                  resolution * resolution * resolution);
}

std::array<double, kNumUtilities> AllGains(const VisibleSet& visible, const UtilityParams& params,
                                           double resolution) {
  const Sums sums = Accumulate(visible, params);
  std::array<double, kNumUtilities> gains{};
  for (int i = 0; i < kNumUtilities; ++i) {
    gains[static_cast<size_t>(i)] =
        FromSums(static_cast<Utility>(i), sums, params, resolution * resolution * resolution);
  }
  return gains;
}

double DiscountedGain(double gain, double path_length, const UtilityParams& params) {
  return gain * std::exp(-params.lambda * path_length);
}

}  // namespace semexp::planner
