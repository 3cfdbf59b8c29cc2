#include "pipeline/map/fusion.h"

#include <algorithm>
#include <array>

namespace semexp::map {

void FuseMax(uint8_t& label, float& confidence, uint8_t observed_label, float observed_confidence,
             float penalty) {
  if (observed_label == 0) return;
  if (label == 0) {
    label = observed_label;
    confidence = observed_confidence;
  } else if (label == observed_label) {
    confidence = 0.5F * (confidence + observed_confidence);
  } else if (observed_confidence > confidence) {
    label = observed_label;
    confidence = observed_confidence * penalty;
  } else {
    confidence *= penalty;
  }
}

namespace {

// Number of listed classes and the probability of each unlisted class.
struct Spread {
  int listed = 0;
  float unlisted = 0;
};

Spread SpreadOf(const TopK& t, int num_classes, bool uniform_if_empty) {
  Spread s;
  for (uint8_t l : t.label) s.listed += l != 0 ? 1 : 0;
  if (s.listed == 0 && uniform_if_empty) {
    s.unlisted = 1.0F / static_cast<float>(num_classes);
    return s;
  }
  const float rest = std::max(0.0F, 1.0F - t.Listed());
  const int others = num_classes - s.listed;
  s.unlisted = others > 0 ? rest / static_cast<float>(others) : 0.0F;
  return s;
}

float ProbOf(const TopK& t, const Spread& s, uint8_t label) {
  for (int i = 0; i < TopK::kSize; ++i) {
    if (t.label[static_cast<size_t>(i)] == label) return t.prob[static_cast<size_t>(i)];
  }
  return s.unlisted;
}

}  // namespace

void FuseBayes(TopK& voxel, const TopK& observed, int num_classes, float floor) {
  const Spread sv = SpreadOf(voxel, num_classes, true);
  const Spread so = SpreadOf(observed, num_classes, true);

  // Classes either side lists (at most 2k); all others share one posterior value.
  std::array<uint8_t, 2 * TopK::kSize> classes{};
  int n = 0;
  for (const TopK* t : {static_cast<const TopK*>(&voxel), &observed}) {
    for (uint8_t l : t->label) {
      if (l != 0 && std::find(classes.begin(), classes.begin() + n, l) == classes.begin() + n) {
        classes[static_cast<size_t>(n++)] = l;
      }
    }
  }
  std::array<double, 2 * TopK::kSize> post{};
  double total = 0;
  for (int i = 0; i < n; ++i) {
    const uint8_t l = classes[static_cast<size_t>(i)];
    post[static_cast<size_t>(i)] = static_cast<double>(std::max(ProbOf(voxel, sv, l), floor)) *
                                   std::max(ProbOf(observed, so, l), floor);
    total += post[static_cast<size_t>(i)];
  }
  const double other =
      static_cast<double>(std::max(sv.unlisted, floor)) * std::max(so.unlisted, floor);
  total += other * (num_classes - n);

  // Rank by posterior (ties: lower class); an insertion sort of at most 2k entries.
  std::array<int, 2 * TopK::kSize> order{};
  for (int i = 0; i < n; ++i) {
    int j = i;
    auto before = [&](int a, int b) {
      const double pa = post[static_cast<size_t>(a)];
      const double pb = post[static_cast<size_t>(b)];
      return pa != pb ? pa > pb : classes[static_cast<size_t>(a)] < classes[static_cast<size_t>(b)];
    };
    while (j > 0 && before(i, order[static_cast<size_t>(j - 1)])) {
      order[static_cast<size_t>(j)] = order[static_cast<size_t>(j - 1)];
      --j;
    }
    order[static_cast<size_t>(j)] = i;
  }
  TopK result;
  for (int r = 0; r < std::min(n, TopK::kSize); ++r) {
    const int i = order[static_cast<size_t>(r)];
    result.label[static_cast<size_t>(r)] = classes[static_cast<size_t>(i)];
    result.prob[static_cast<size_t>(r)] = static_cast<float>(post[static_cast<size_t>(i)] / total);
  }
  voxel = result;
}

}  // namespace semexp::map
