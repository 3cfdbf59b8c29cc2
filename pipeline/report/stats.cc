#include "pipeline/report/stats.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>

namespace semexp::report {

double StudentT975(int df) {
  // Standard table values; beyond 30 the quantile is interpolated in 1/df towards the normal's.
  static constexpr std::array<double, 30> kT = {
      12.7062, 4.3027, 3.1824, 2.7764, 2.5706, 2.4469, 2.3646, 2.3060, 2.2622, 2.2281,
      2.2010,  2.1788, 2.1604, 2.1448, 2.1314, 2.1199, 2.1098, 2.1009, 2.0930, 2.0860,
      2.0796,  2.0739, 2.0687, 2.0639, 2.0595, 2.0555, 2.0518, 2.0484, 2.0452, 2.0423};
  if (df < 1) return NAN;
  if (df <= 30) return kT[static_cast<size_t>(df - 1)];
  constexpr double kNormal = 1.959964;
  return kNormal + (kT[29] - kNormal) * 30.0 / df;
}

Summary Summarize(const std::vector<double>& values) {
  Summary s;
  s.n = static_cast<int>(values.size());
  if (values.empty()) return s;
  double sum = 0;
  for (double v : values) sum += v;
  s.mean = sum / s.n;
  if (s.n < 2) return s;
  double ss = 0;
  for (double v : values) ss += (v - s.mean) * (v - s.mean);
  const double sd = std::sqrt(ss / (s.n - 1));
  s.half_width = StudentT975(s.n - 1) * sd / std::sqrt(static_cast<double>(s.n));
  return s;
}

double SignFlipPValue(const std::vector<double>& d) {
  std::vector<double> a;
  double observed = 0;
  for (double v : d) {
    if (v != 0) a.push_back(std::abs(v));
    observed += v;
  }
  if (a.empty()) return 1.0;
  observed = std::abs(observed);
  const double eps = 1e-9 * std::accumulate(a.begin(), a.end(), 0.0);  // sums equal up to rounding
  const size_t n = a.size();
  if (n > 20) {
    double ss = 0;
    for (double v : a) ss += v * v;
    return std::min(1.0, std::erfc(observed / std::sqrt(2 * ss)));
  }
  uint64_t at_least = 0;
  for (uint64_t signs = 0; signs < (uint64_t{1} << n); ++signs) {
    double sum = 0;
    for (size_t i = 0; i < n; ++i) sum += (signs >> i & 1U) != 0 ? -a[i] : a[i];
    if (std::abs(sum) >= observed - eps) ++at_least;
  }
  return static_cast<double>(at_least) / static_cast<double>(uint64_t{1} << n);
}

std::vector<double> HolmAdjust(const std::vector<double>& p) {
  std::vector<size_t> order(p.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return p[a] < p[b]; });
  std::vector<double> adjusted(p.size());
  double running = 0;
  for (size_t k = 0; k < order.size(); ++k) {
    const double scaled = static_cast<double>(order.size() - k) * p[order[k]];
    running = std::max(running, std::min(1.0, scaled));
    adjusted[order[k]] = running;
  }
  return adjusted;
}

}  // namespace semexp::report
