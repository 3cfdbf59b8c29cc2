#include <algorithm>
#include <cmath>
#include <utility>

#include "pipeline/cloud/cloud.h"
#include "pipeline/core/error.h"

namespace semexp::cloud {
namespace {

using VoxelKey = std::array<int64_t, 3>;

struct Keyed {
  VoxelKey key;
  uint32_t index;  // into the input cloud; ties in key keep input order (determinism)
};

// Sums over the points of one class within one voxel.
struct ClassSum {
  double confidence = 0;
  size_t count = 0;
};

bool Better(uint32_t label, const ClassSum& sum, uint32_t best_label, const ClassSum& best) {
  if (sum.confidence != best.confidence) return sum.confidence > best.confidence;
  if (sum.count != best.count) return sum.count > best.count;
  return label < best_label;
}

// A few classes per voxel: a linear search in a reused vector beats a map.
template <typename T>
T& Slot(std::vector<std::pair<uint32_t, T>>& slots, uint32_t label) {
  for (auto& [l, value] : slots) {
    if (l == label) return value;
  }
  return slots.emplace_back(label, T{}).second;
}

// Per-voxel scratch space, reused across voxels.
struct Scratch {
  std::vector<std::pair<uint32_t, ClassSum>> sums;
  std::vector<std::pair<uint32_t, double>> alt;  // other classes' summed rank-2..3 probability
};

// The output point of one voxel (points `begin..end` of `keyed`).
AnnotatedPoint Reduce(const AnnotatedCloud& cloud, const std::vector<Keyed>& keyed, size_t begin,
                      size_t end, Scratch& scratch) {
  scratch.sums.clear();
  for (size_t i = begin; i < end; ++i) {
    const AnnotatedPoint& p = cloud.points[keyed[i].index];
    ClassSum& s = Slot(scratch.sums, p.label);
    s.confidence += p.confidence;
    ++s.count;
  }
  uint32_t label = scratch.sums.front().first;
  ClassSum best = scratch.sums.front().second;
  for (const auto& [l, s] : scratch.sums) {
    if (Better(l, s, label, best)) {
      label = l;
      best = s;
    }
  }

  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  scratch.alt.clear();
  for (size_t i = begin; i < end; ++i) {
    const AnnotatedPoint& p = cloud.points[keyed[i].index];
    if (p.label != label) continue;
    position += p.p_W.cast<double>();
    for (size_t k = 0; k < p.label_alt.size(); ++k) {
      if (p.label_alt[k] != 0 && p.label_alt[k] != label) {
        Slot(scratch.alt, p.label_alt[k]) += p.confidence_alt[k];
      }
    }
  }
  const double n = static_cast<double>(best.count);
  AnnotatedPoint out;
  out.p_W = (position / n).cast<float>();
  out.label = label;
  out.confidence = static_cast<float>(best.confidence / n);
  if (!cloud.has_topk) return out;
  // Larger mean probability first, ties to the smaller label.
  std::sort(scratch.alt.begin(), scratch.alt.end(), [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second > b.second : a.first < b.first;
  });
  for (size_t k = 0; k < out.label_alt.size() && k < scratch.alt.size(); ++k) {
    out.label_alt[k] = scratch.alt[k].first;
    out.confidence_alt[k] = static_cast<float>(scratch.alt[k].second / n);
  }
  return out;
}

}  // namespace

AnnotatedCloud VoxelDownsample(const AnnotatedCloud& cloud, double voxel_size) {
  Require(std::isfinite(voxel_size) && voxel_size > 0, "", "downsample", "voxel size must be > 0");
  std::vector<Keyed> keyed(cloud.points.size());
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i].p_W;
    for (int a = 0; a < 3; ++a) {
      keyed[i].key[a] = static_cast<int64_t>(std::floor(static_cast<double>(p[a]) / voxel_size));
    }
    keyed[i].index = static_cast<uint32_t>(i);
  }
  std::sort(keyed.begin(), keyed.end(), [](const Keyed& a, const Keyed& b) {
    return a.key != b.key ? a.key < b.key : a.index < b.index;
  });

  AnnotatedCloud out;
  out.T_W_C = cloud.T_W_C;
  out.has_topk = cloud.has_topk;
  Scratch scratch;
  for (size_t begin = 0; begin < keyed.size();) {
    size_t end = begin + 1;
    while (end < keyed.size() && keyed[end].key == keyed[begin].key) ++end;
    out.points.push_back(Reduce(cloud, keyed, begin, end, scratch));
    begin = end;
  }
  return out;
}

}  // namespace semexp::cloud
