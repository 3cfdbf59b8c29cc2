#include "pipeline/stages/render_plots.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <utility>

#include "pipeline/core/error.h"
#include "pipeline/db/metrics.h"

namespace semexp::stages {

namespace {

constexpr double kMaxLuminance = 0.6;  // paler colours barely show as lines on white
constexpr double kMinDistance = 80;    // "redmean" RGB distance below which two lines look alike

double Linear(uint8_t c) {
  const double v = c / 255.0;
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

// Relative luminance (sRGB, WCAG): 0 black .. 1 white.
double Luminance(const Rgb& c) {
  return 0.2126 * Linear(c[0]) + 0.7152 * Linear(c[1]) + 0.0722 * Linear(c[2]);
}

// A cheap perceptual colour distance (weights by the mean red), 0 .. ~765.
double Distance(const Rgb& a, const Rgb& b) {
  const double mean_red = (a[0] + b[0]) / 2.0;
  const double dr = a[0] - b[0];
  const double dg = a[1] - b[1];
  const double db = a[2] - b[2];
  return std::sqrt((2 + mean_red / 256) * dr * dr + 4 * dg * dg +
                   (2 + (255 - mean_red) / 256) * db * db);
}

Rgb ParseHex(const std::string& hex) {
  Rgb c{};
  for (size_t k = 0; k < 3; ++k) {
    c[k] = static_cast<uint8_t>(std::stoi(hex.substr(1 + 2 * k, 2), nullptr, 16));
  }
  return c;
}

bool Distinct(const Rgb& c, const std::vector<Rgb>& chosen) {
  return std::all_of(chosen.begin(), chosen.end(),
                     [&](const Rgb& o) { return Distance(c, o) >= kMinDistance; });
}

// The recorded --confidence-threshold of the metrics run that wrote the rows, or "".
std::string RecordedThreshold(db::Database& database) {
  const std::optional<std::string> recorded = db::MetricsRunOptionsJson(database);
  if (!recorded) return "";
  const nlohmann::json options = nlohmann::json::parse(*recorded, nullptr, false);
  if (!options.is_object()) return "";
  const auto it = options.find("confidence-threshold");
  if (it == options.end() || !it->is_string()) return "";
  const std::string text = it->get<std::string>();
  try {
    size_t used = 0;
    const double value = std::stod(text, &used);
    if (used != text.size()) return "";
    std::array<char, 32> s{};
    std::snprintf(s.data(), s.size(), "%g", value);
    return s.data();
  } catch (const std::exception&) {
    return "";
  }
}

std::vector<double> Percent(const std::vector<double>& fractions) {
  std::vector<double> percent;
  for (double f : fractions) percent.push_back(100 * f);
  return percent;
}

plot::Series Line(std::string title, const std::vector<double>& x, std::vector<double> y) {
  plot::Series s;
  s.title = std::move(title);
  s.x = x;
  s.y = std::move(y);
  return s;
}

double Last(const std::vector<double>& v) {
  for (auto it = v.rbegin(); it != v.rend(); ++it) {
    if (!std::isnan(*it)) return *it;
  }
  return 0;
}

plot::Plot ClassesPlot(const RunMetrics& m, const LabelSet& labels, const std::string& run_name) {
  plot::Plot p;
  p.name = "classes";
  p.title = run_name + ": occupied voxels per class";
  p.xlabel = "iteration";
  p.ylabel = "occupied voxels (log scale)";
  // A wall has thousands of voxels, a small object tens.
  p.log_y = true;
  // One entry per class: keep them off the curves.
  p.key = "outside right top";
  // Largest classes first, so they keep their own colours and lead the legend.
  std::vector<std::pair<int, const std::vector<double>*>> classes;
  for (const auto& [id, voxels] : m.class_voxels) classes.emplace_back(id, &voxels);
  std::stable_sort(classes.begin(), classes.end(),
                   [](const auto& a, const auto& b) { return Last(*a.second) > Last(*b.second); });
  std::vector<Rgb> wanted;
  for (const auto& [id, voxels] : classes) {
    const bool known = labels.Contains(id);
    p.series.push_back(
        Line(known ? labels.at(id).name : "class " + std::to_string(id), m.iteration, *voxels));
    wanted.push_back(known ? labels.at(id).color : ParseHex(plot::Palette()[0]));
  }
  const std::vector<std::string> colors = ClassColors(wanted);
  for (size_t i = 0; i < p.series.size(); ++i) p.series[i].color = colors[i];
  return p;
}

}  // namespace

RunMetrics ReadRunMetrics(db::Database& database, const fs::path& db_path) {
  RunMetrics m;
  std::map<int64_t, size_t> index;
  for (const db::IterationMetricsRow& r : db::ReadIterationMetrics(database)) {
    index[r.iteration] = m.iteration.size();
    m.iteration.push_back(static_cast<double>(r.iteration));
    m.coverage_bounds.push_back(r.coverage_bounds);
    m.coverage_observable.push_back(r.coverage_observable);
    m.free.push_back(static_cast<double>(r.free));
    m.occupied_unlabelled.push_back(static_cast<double>(r.occupied_unlabelled));
    m.occupied_low_conf.push_back(static_cast<double>(r.occupied_low_conf));
    m.occupied_high_conf.push_back(static_cast<double>(r.occupied_high_conf));
    m.unknown.push_back(static_cast<double>(r.unknown));
  }
  Require(!m.iteration.empty(), db_path.string(), "iteration_metrics",
          "empty (run semexp-metrics first)");

  for (const db::ClassMetricsRow& c :
       db::ReadClassMetrics(database, db::ClassRows::kEverOccupied)) {
    const auto found = index.find(c.iteration);
    if (found == index.end()) continue;  // cannot happen: class_metrics references iterations
    auto [voxels, added] = m.class_voxels.try_emplace(c.class_id);
    if (added) voxels->second.assign(m.iteration.size(), std::nan(""));
    voxels->second[found->second] = static_cast<double>(c.occupied_voxels);
  }
  const std::string threshold = RecordedThreshold(database);
  if (!threshold.empty()) m.confidence_threshold = threshold;
  return m;
}

std::vector<std::string> ClassColors(const std::vector<Rgb>& wanted) {
  const std::vector<std::string>& palette = plot::Palette();
  std::vector<Rgb> chosen;
  std::vector<std::string> colors;
  size_t next = 0;  // the palette colour to try first
  for (const Rgb& w : wanted) {
    Rgb c = w;
    if (Luminance(w) > kMaxLuminance || !Distinct(w, chosen)) {
      size_t pick = next;
      for (size_t k = 0; k < palette.size(); ++k) {
        if (Distinct(ParseHex(palette[(next + k) % palette.size()]), chosen)) {
          pick = next + k;
          break;
        }
      }
      c = ParseHex(palette[pick % palette.size()]);
      next = pick + 1;
    }
    chosen.push_back(c);
    colors.push_back(RgbHex(c));
  }
  return colors;
}

std::vector<plot::Plot> RunPlots(const RunMetrics& m, const LabelSet& labels,
                                 const std::string& run_name) {
  plot::Plot coverage;
  coverage.name = "coverage";
  coverage.title = run_name + ": coverage";
  coverage.xlabel = "iteration";
  coverage.ylabel = "coverage [%]";
  coverage.ymin = 0;
  coverage.ymax = 100;
  coverage.series = {Line("of the bounds box", m.iteration, Percent(m.coverage_bounds)),
                     Line("of the observable voxels", m.iteration, Percent(m.coverage_observable))};
  coverage.series[1].dashed = true;  // the two often nearly coincide: keep both visible

  plot::Plot types;
  types.name = "voxel_types";
  types.title = run_name + ": voxel types";
  types.xlabel = "iteration";
  types.ylabel = "voxels (log scale)";
  types.log_y = true;  // free and unknown outnumber the occupied kinds by orders of magnitude
  types.key = "outside right top";
  const std::string& t = m.confidence_threshold;
  types.series = {Line("free", m.iteration, m.free),
                  Line("occupied, unlabelled", m.iteration, m.occupied_unlabelled),
                  Line("occupied, conf < " + t, m.iteration, m.occupied_low_conf),
                  Line("occupied, conf ≥ " + t, m.iteration, m.occupied_high_conf),
                  Line("unknown", m.iteration, m.unknown)};
  types.series[4].dashed = true;  // the space still to explore

  std::vector<plot::Plot> plots = {coverage, types};
  if (!m.class_voxels.empty()) plots.push_back(ClassesPlot(m, labels, run_name));
  return plots;
}

}  // namespace semexp::stages
