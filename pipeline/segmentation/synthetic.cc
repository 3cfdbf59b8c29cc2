#include "pipeline/segmentation/synthetic.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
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
  g.points_C.assign(labels_gt.data.size(), Eigen::Vector3d::Zero());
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

// cos of the angle between the viewing ray and the surface normal estimated from the depth;
// 1 (head-on) where no normal can be estimated.
double CosIncidence(const FrameGeometry& g, int x, int y) {
  const Eigen::Vector3d n = Tangent(g, x, y, 1, 0).cross(Tangent(g, x, y, 0, 1));
  const Eigen::Vector3d& ray = g.points_C[g.Index(x, y)];
  const double norms = n.norm() * ray.norm();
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

// Smooth noise: uniform values on a coarse grid, bilinear in between.
class NoiseField {
 public:
  NoiseField(int width, int height, double cell, double amplitude, std::mt19937_64& rng)
      : cell_(std::max(1.0, cell)),
        nx_(static_cast<int>((width - 1) / cell_) + 2),
        ny_(static_cast<int>((height - 1) / cell_) + 2) {
    values_.resize(static_cast<size_t>(nx_) * ny_);
    for (double& v : values_) v = (2 * Uniform(rng) - 1) * amplitude;
  }

  double At(int x, int y) const {
    const double fx = x / cell_;
    const double fy = y / cell_;
    const int ix = std::min(static_cast<int>(fx), nx_ - 2);
    const int iy = std::min(static_cast<int>(fy), ny_ - 2);
    const double tx = fx - ix;
    const double ty = fy - iy;
    const double top = (1 - tx) * V(ix, iy) + tx * V(ix + 1, iy);
    const double bottom = (1 - tx) * V(ix, iy + 1) + tx * V(ix + 1, iy + 1);
    return (1 - ty) * top + ty * bottom;
  }

 private:
  double V(int ix, int iy) const { return values_[static_cast<size_t>(iy) * nx_ + ix]; }

  double cell_;
  int nx_;
  int ny_;
  std::vector<double> values_;
};

// Connected components (4-neighbours, same class) cut by a grid of `cell` pixels (0 = no grid),
// numbered in raster order of their first pixel. Pixels without class get -1.
std::vector<int> Regions(const FrameGeometry& g, double cell, int* count) {
  std::vector<int> region(g.cls.size(), -1);
  auto cell_of = [&](int x, int y) {
    if (cell <= 0) return 0;
    return static_cast<int>(y / cell) * 100000 + static_cast<int>(x / cell);
  };
  std::vector<std::pair<int, int>> stack;
  *count = 0;
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const size_t start = g.Index(x, y);
      if (g.cls[start] < 0 || region[start] >= 0) continue;
      const int id = (*count)++;
      const int c = g.cls[start];
      const int home = cell_of(x, y);
      region[start] = id;
      stack.assign(1, {x, y});
      while (!stack.empty()) {
        const auto [px, py] = stack.back();
        stack.pop_back();
        for (const auto& [qx, qy] : {std::pair{px + 1, py}, std::pair{px - 1, py},
                                     std::pair{px, py + 1}, std::pair{px, py - 1}}) {
          if (!g.Same(qx, qy, c) || cell_of(qx, qy) != home) continue;
          const size_t q = g.Index(qx, qy);
          if (region[q] >= 0) continue;
          region[q] = id;
          stack.emplace_back(qx, qy);
        }
      }
    }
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
                                   uint64_t frame_seed) {
  std::mt19937_64 rng(frame_seed);
  const FrameGeometry g = Backproject(camera, labels_gt, depth);
  const double px = g.width / m.reference_width;  // this image's pixels per reference pixel
  const cv::Mat boundary = BoundaryDistance(g);
  const NoiseField noise(g.width, g.height, m.noise_cell_px * px, m.noise_amplitude, rng);

  std::vector<double> conf(g.cls.size(), 0.0);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const size_t i = g.Index(x, y);
      if (g.cls[i] < 0) continue;
      const double range = g.points_C[i].norm();
      const double f_dist = m.peak * std::exp(-m.falloff * std::max(0.0, range - m.full_range));
      const double f_angle =
          std::pow(std::max(m.angle_floor, CosIncidence(g, x, y)), m.angle_exponent);
      const double b = boundary.at<float>(y, x);
      const double f_boundary = 1 - m.boundary_drop * std::exp(-b / (m.boundary_width_px * px));
      conf[i] = std::clamp(f_dist * f_angle * f_boundary + noise.At(x, y), m.confidence_min,
                           m.confidence_max);
    }
  }

  int regions = 0;
  const std::vector<int> region = Regions(g, m.region_px * px, &regions);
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

  FrameSegmentation out = EmptyFrame(g.width, g.height, true);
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
