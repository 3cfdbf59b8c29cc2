#include "pipeline/segmentation/synthetic.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "pipeline/segmentation/topk.h"

namespace semexp::segmentation {
namespace {

// Uniform in [0, 1) from the top 53 bits of the generator: unlike std::uniform_real_distribution
// the same on every standard library, so outputs do not depend on the toolchain.
double Uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Per-pixel inputs of one frame: the true class (-1 = none) and the back-projected point.
struct FrameGeometry {
  int width = 0;
  int height = 0;
  std::vector<int> cls;
  std::vector<Eigen::Vector3d> points_C;

  size_t Index(int x, int y) const { return static_cast<size_t>(y) * width + x; }
  bool Same(int x, int y, int c) const {
    return x >= 0 && y >= 0 && x < width && y < height && cls[Index(x, y)] == c;
  }
};

FrameGeometry Backproject(const PinholeCamera& camera, const ImageU8& labels_gt,
                          const ImageU16& depth) {
  FrameGeometry g;
  g.width = labels_gt.width;
  g.height = labels_gt.height;
  g.cls.assign(labels_gt.data.size(), -1);
  g.points_C.resize(labels_gt.data.size());  // set where cls >= 0, read nowhere else
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const uint16_t raw = depth.at(x, y);
      const uint8_t gt = labels_gt.at(x, y);
      if (raw == 0 || gt == 0) continue;
      const size_t i = g.Index(x, y);
      g.cls[i] = gt - 1;
      g.points_C[i] = camera.Backproject(x, y, raw / camera.depth_scale);
    }
  }
  return g;
}

// Difference of points along (dx, dy) within the pixel's own class: central where both sides
// belong to it, one-sided at its edge, zero when isolated.
Eigen::Vector3d Tangent(const FrameGeometry& g, int x, int y, int dx, int dy) {
  const int c = g.cls[g.Index(x, y)];
  const bool fwd = g.Same(x + dx, y + dy, c);
  const bool back = g.Same(x - dx, y - dy, c);
  const Eigen::Vector3d& p = g.points_C[g.Index(x, y)];
  if (fwd && back) return g.points_C[g.Index(x + dx, y + dy)] - g.points_C[g.Index(x - dx, y - dy)];
  if (fwd) return g.points_C[g.Index(x + dx, y + dy)] - p;
  if (back) return p - g.points_C[g.Index(x - dx, y - dy)];
  return Eigen::Vector3d::Zero();
}

// The surface normal estimated from the depth (not unit length; zero where none can be).
Eigen::Vector3d Normal(const FrameGeometry& g, int x, int y) {
  return Tangent(g, x, y, 1, 0).cross(Tangent(g, x, y, 0, 1));
}

// cos of the angle between the viewing ray `ray` (length `range`) and the normal `n`; 1 (head-on)
// where no normal could be estimated.
double CosIncidence(const Eigen::Vector3d& n, const Eigen::Vector3d& ray, double range) {
  const double norms = n.norm() * range;
  if (norms <= 0) return 1.0;
  return std::min(1.0, std::abs(n.dot(ray)) / norms);
}

// Pixels to the nearest pixel whose 4-neighbourhood holds another label (0 = no data counts).
cv::Mat BoundaryDistance(const FrameGeometry& g) {
  cv::Mat mask(g.height, g.width, CV_8U, cv::Scalar(255));
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const int c = g.cls[g.Index(x, y)];
      const bool edge =
          (x > 0 && !g.Same(x - 1, y, c)) || (x + 1 < g.width && !g.Same(x + 1, y, c)) ||
          (y > 0 && !g.Same(x, y - 1, c)) || (y + 1 < g.height && !g.Same(x, y + 1, c));
      if (edge) mask.at<uint8_t>(y, x) = 0;
    }
  }
  cv::Mat dist;
  cv::distanceTransform(mask, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  return dist;
}

// Smooth noise: uniform values on a coarse grid, bilinear in between. Each column's and row's grid
// cell and fraction are computed once per frame, not once per pixel.
class NoiseField {
 public:
  NoiseField(int width, int height, double cell, double amplitude, std::mt19937_64& rng)
      : cell_(std::max(1.0, cell)),
        nx_(static_cast<int>((width - 1) / cell_) + 2),
        ny_(static_cast<int>((height - 1) / cell_) + 2),
        columns_(Axis(width, nx_)),
        rows_(Axis(height, ny_)) {
    values_.resize(static_cast<size_t>(nx_) * ny_);
    for (double& v : values_) v = (2 * Uniform(rng) - 1) * amplitude;
  }

  double At(int x, int y) const {
    const auto [ix, tx] = columns_[static_cast<size_t>(x)];
    const auto [iy, ty] = rows_[static_cast<size_t>(y)];
    const double top = (1 - tx) * V(ix, iy) + tx * V(ix + 1, iy);
    const double bottom = (1 - tx) * V(ix, iy + 1) + tx * V(ix + 1, iy + 1);
    return (1 - ty) * top + ty * bottom;
  }

 private:
  struct Sample {
    int index;        // grid point at or before the pixel
    double fraction;  // the pixel's position between it and the next
  };
  std::vector<Sample> Axis(int pixels, int points) const {
    std::vector<Sample> axis(static_cast<size_t>(pixels));
    for (int p = 0; p < pixels; ++p) {
      const double f = p / cell_;
      const int i = std::min(static_cast<int>(f), points - 2);
      axis[static_cast<size_t>(p)] = {i, f - i};
    }
    return axis;
  }
  double V(int ix, int iy) const { return values_[static_cast<size_t>(iy) * nx_ + ix]; }

  double cell_;
  int nx_;
  int ny_;
  std::vector<Sample> columns_;
  std::vector<Sample> rows_;
  std::vector<double> values_;
};

// f_boundary(b) = 1 - drop · exp(-b / width) for distances b of one frame's distance transform,
// which takes few distinct values (exact Euclidean pixel distances): a direct-mapped cache by the
// float's bits returns the value computed the first time, bit for bit.
class BoundaryFactor {
 public:
  BoundaryFactor(double drop, double width) : drop_(drop), width_(width) {
    keys_.fill(kEmpty);
  }

  double operator()(float b) {
    uint32_t bits = 0;
    std::memcpy(&bits, &b, sizeof bits);
    const size_t slot = (bits * 2654435761U) >> (32 - kBits);
    if (keys_[slot] != bits) {
      keys_[slot] = bits;
      values_[slot] = 1 - drop_ * std::exp(-static_cast<double>(b) / width_);
    }
    return values_[slot];
  }

 private:
  static constexpr int kBits = 12;
  static constexpr uint32_t kEmpty = 0xFFFFFFFFU;  // a NaN: no distance has these bits
  double drop_;
  double width_;
  std::array<uint32_t, size_t{1} << kBits> keys_{};
  std::array<double, size_t{1} << kBits> values_{};
};

// Connected components (4-neighbours, same class) cut by a grid of `cell` pixels (0 = no grid),
// numbered in raster order of their first pixel. Pixels without class get -1. Two passes: each
// pixel is joined to its left and upper neighbours (union-find over pixel indices, the smaller
// index the root), then components are numbered as the raster scan first meets them.
std::vector<int> Regions(const FrameGeometry& g, double cell, int* count) {
  // The grid cell of each column and row, computed once.
  auto cells = [cell](int pixels, int scale) {
    std::vector<int> of(static_cast<size_t>(pixels), 0);
    if (cell <= 0) return of;
    for (int p = 0; p < pixels; ++p) of[static_cast<size_t>(p)] = static_cast<int>(p / cell) * scale;
    return of;
  };
  const std::vector<int> column_cell = cells(g.width, 1);
  const std::vector<int> row_cell = cells(g.height, 100000);
  std::vector<int> parent(g.cls.size(), -1);
  auto root = [&parent](int i) {
    while (parent[static_cast<size_t>(i)] != i) {
      const int up = parent[static_cast<size_t>(i)];
      parent[static_cast<size_t>(i)] = parent[static_cast<size_t>(up)];  // path halving
      i = up;
    }
    return i;
  };
  auto join = [&](int a, int b) {
    const int ra = root(a);
    const int rb = root(b);
    if (ra < rb) parent[static_cast<size_t>(rb)] = ra;
    if (rb < ra) parent[static_cast<size_t>(ra)] = rb;
  };
  for (int y = 0; y < g.height; ++y) {
    const int row = row_cell[static_cast<size_t>(y)];
    const bool same_row_cell_above = y > 0 && row_cell[static_cast<size_t>(y - 1)] == row;
    for (int x = 0; x < g.width; ++x) {
      const auto i = static_cast<int>(g.Index(x, y));
      const int c = g.cls[static_cast<size_t>(i)];
      if (c < 0) continue;
      parent[static_cast<size_t>(i)] = i;
      if (x > 0 && g.cls[static_cast<size_t>(i - 1)] == c &&
          column_cell[static_cast<size_t>(x - 1)] == column_cell[static_cast<size_t>(x)]) {
        join(i - 1, i);
      }
      if (same_row_cell_above && g.cls[static_cast<size_t>(i - g.width)] == c) join(i - g.width, i);
    }
  }
  std::vector<int> region(g.cls.size(), -1);
  *count = 0;
  for (size_t i = 0; i < region.size(); ++i) {
    if (parent[i] < 0) continue;
    const auto r = static_cast<size_t>(root(static_cast<int>(i)));
    region[i] = r == i ? (*count)++ : region[r];  // a root is its component's first pixel
  }
  return region;
}

// The partner a region is confused with, or -1. Always draws two numbers, so the stream does not
// depend on earlier outcomes.
int DrawConfusion(const NoiseModel& m, const std::vector<Partner>& partners, double mean_c,
                  std::mt19937_64& rng) {
  const double u_confuse = Uniform(rng);
  const double u_partner = Uniform(rng);
  if (partners.empty() || !(mean_c < m.confusion_threshold)) return -1;
  const double ramp = (m.confusion_threshold - mean_c) / (m.confusion_threshold - m.confusion_full);
  if (u_confuse >= m.confusion_max_probability * std::min(1.0, ramp)) return -1;
  double total = 0;
  for (const Partner& p : partners) total += p.weight;
  double pick = u_partner * total;
  for (const Partner& p : partners) {
    if (pick < p.weight) return p.cls;
    pick -= p.weight;
  }
  return partners.back().cls;
}

Ranked Rank(const NoiseModel& m, const std::vector<Partner>& partners, int true_cls, int confused,
            double c) {
  Ranked r;
  const double rest = 1 - c;
  const auto p2 = static_cast<float>(std::min(c, m.second_share * rest));
  const auto p3 = static_cast<float>(std::min(static_cast<double>(p2), m.third_share * rest));
  r.prob = {static_cast<float>(c), p2, p3};
  // Ranks 2-3: the true class when confused, else the most plausible partners (a fixed array:
  // this runs once per pixel).
  std::array<int, kTopK - 1> alternatives{};
  size_t n = 0;
  if (confused >= 0) alternatives[n++] = true_cls;
  for (const Partner& p : partners) {
    if (n == alternatives.size()) break;
    if (p.cls != confused) alternatives[n++] = p.cls;
  }
  r.cls[0] = confused >= 0 ? confused : true_cls;
  for (size_t k = 1; k < kTopK; ++k) {
    if (k - 1 < n) {
      r.cls[k] = alternatives[k - 1];
    } else {
      r.prob[k] = 0;
    }
  }
  return r;
}

// Every pixel's confidence c (schemas/segmentation.md), 0 where the pixel has no class.
std::vector<double> Confidences(const NoiseModel& m, const FrameGeometry& g,
                                const cv::Mat& boundary, const NoiseField& noise, double px) {
  BoundaryFactor f_boundary(m.boundary_drop, m.boundary_width_px * px);
  std::vector<double> conf(g.cls.size(), 0.0);
  // Row by row in passes: the normals (branching on neighbours), then the geometric terms (square
  // roots and a division per pixel, independent from pixel to pixel, so they overlap in the
  // core), then the rest.
  std::vector<double> range(static_cast<size_t>(g.width));
  std::vector<double> cos_incidence(static_cast<size_t>(g.width));
  std::vector<Eigen::Vector3d> normal(static_cast<size_t>(g.width));
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      if (g.cls[g.Index(x, y)] >= 0) normal[static_cast<size_t>(x)] = Normal(g, x, y);
    }
    for (int x = 0; x < g.width; ++x) {
      const size_t i = g.Index(x, y);
      if (g.cls[i] < 0) continue;
      const auto c = static_cast<size_t>(x);
      range[c] = g.points_C[i].norm();
      cos_incidence[c] = CosIncidence(normal[c], g.points_C[i], range[c]);
    }
    for (int x = 0; x < g.width; ++x) {
      const size_t i = g.Index(x, y);
      if (g.cls[i] < 0) continue;
      const auto c = static_cast<size_t>(x);
      // Within full_range the exponent is -0 and exp gives exactly 1.
      const double f_dist = range[c] <= m.full_range
                                ? m.peak
                                : m.peak * std::exp(-m.falloff * (range[c] - m.full_range));
      const double f_angle = std::pow(std::max(m.angle_floor, cos_incidence[c]), m.angle_exponent);
      conf[i] = std::clamp(f_dist * f_angle * f_boundary(boundary.at<float>(y, x)) +
                               noise.At(x, y),
                           m.confidence_min, m.confidence_max);
    }
  }
  return conf;
}

// Per region of `region` (`regions` of them): the partner class it is confused with, or -1, drawn
// in region order from its mean confidence.
std::vector<int> ConfusedPartners(const NoiseModel& m, const FrameGeometry& g,
                                  const std::vector<int>& region, int regions,
                                  const std::vector<double>& conf, std::mt19937_64& rng) {
  std::vector<double> sum(static_cast<size_t>(regions), 0.0);
  std::vector<int> count(static_cast<size_t>(regions), 0);
  std::vector<int> region_cls(static_cast<size_t>(regions), -1);
  for (size_t i = 0; i < region.size(); ++i) {
    if (region[i] < 0) continue;
    const auto r = static_cast<size_t>(region[i]);
    sum[r] += conf[i];
    ++count[r];
    region_cls[r] = g.cls[i];
  }
  std::vector<int> confused(static_cast<size_t>(regions), -1);
  for (size_t r = 0; r < confused.size(); ++r) {
    confused[r] =
        DrawConfusion(m, m.partners[static_cast<size_t>(region_cls[r])], sum[r] / count[r], rng);
  }
  return confused;
}

}  // namespace

uint64_t FrameSeed(uint64_t seed, std::string_view timestamp) {
  uint64_t hash = 14695981039346656037ULL;  // FNV-1a 64
  for (const char ch : timestamp) {
    hash ^= static_cast<unsigned char>(ch);
    hash *= 1099511628211ULL;
  }
  return SplitMix64(hash ^ SplitMix64(seed));
}

FrameSegmentation SegmentSynthetic(const NoiseModel& m, const PinholeCamera& camera,
                                   const ImageU8& labels_gt, const ImageU16& depth,
                                   uint64_t frame_seed, bool with_topk) {
  std::mt19937_64 rng(frame_seed);
  const FrameGeometry g = Backproject(camera, labels_gt, depth);
  const double px = g.width / m.reference_width;  // this image's pixels per reference pixel
  const cv::Mat boundary = BoundaryDistance(g);
  const NoiseField noise(g.width, g.height, m.noise_cell_px * px, m.noise_amplitude, rng);
  const std::vector<double> conf = Confidences(m, g, boundary, noise, px);
  int regions = 0;
  const std::vector<int> region = Regions(g, m.region_px * px, &regions);
  const std::vector<int> confused = ConfusedPartners(m, g, region, regions, conf, rng);

  FrameSegmentation out = EmptyFrame(g.width, g.height, with_topk);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const size_t i = g.Index(x, y);
      if (g.cls[i] < 0) continue;
      const int c = g.cls[i];
      SetPixel(out, x, y,
               Rank(m, m.partners[static_cast<size_t>(c)], c,
                    confused[static_cast<size_t>(region[i])], conf[i]));
    }
  }
  return out;
}

}  // namespace semexp::segmentation
