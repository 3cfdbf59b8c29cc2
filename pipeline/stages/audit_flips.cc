// semexp-audit flips: voxels ranked by label flips, with per-class and per-mode summaries.
#include <nlohmann/json.hpp>

#include <algorithm>

#include "pipeline/app/stage.h"
#include "pipeline/stages/audit.h"
#include "pipeline/audit/flips.h"
#include "pipeline/audit/history.h"
#include "pipeline/core/error.h"

namespace semexp::stages {

using namespace semexp::audit;
namespace {

using Json = nlohmann::ordered_json;  // keys in the documented order

constexpr size_t kTopPairs = 10;  // from → to pairs listed in the table
constexpr int kMetres = 4;        // decimals of centres in CSV and JSON

std::string Percent(int64_t part, int64_t whole) {
  return whole == 0 ? "-" : FixedText(100.0 * static_cast<double>(part) / whole, 1) + " %";
}

std::string RunsText(const std::vector<int64_t>& runs) {
  std::string text;
  for (int64_t r : runs) {
    if (!text.empty()) text += ',';
    text += std::to_string(r);
  }
  return text;
}

// Pairs by flips, most first (ties: class ids).
std::vector<std::pair<std::pair<int, int>, int64_t>> RankedPairs(const FlipSummary& s) {
  std::vector<std::pair<std::pair<int, int>, int64_t>> pairs(s.pairs.begin(), s.pairs.end());
  std::stable_sort(pairs.begin(), pairs.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  return pairs;
}

std::vector<std::pair<int, ClassFlips>> RankedClasses(const FlipSummary& s) {
  std::vector<std::pair<int, ClassFlips>> classes(s.classes.begin(), s.classes.end());
  std::stable_sort(classes.begin(), classes.end(), [](const auto& a, const auto& b) {
    return a.second.from + a.second.to > b.second.from + b.second.to;
  });
  return classes;
}

// The top voxels by flips, one row each.
std::string TopVoxelsTable(const RunHistory& h, const FlipReport& r) {
  using A = Table::Align;
  Table voxels({{"rank", A::kRight},
                {"key_x", A::kRight},
                {"key_y", A::kRight},
                {"key_z", A::kRight},
                {"x", A::kRight},
                {"y", A::kRight},
                {"z", A::kRight},
                {"updates", A::kRight},
                {"flips", A::kRight},
                {"first", A::kLeft},
                {"last", A::kLeft},
                {"fusion", A::kLeft}});
  for (size_t i = 0; i < r.top.size(); ++i) {
    const VoxelFlips& v = r.top[i];
    const Eigen::Vector3d c = h.grid().Centre(v.key);
    voxels.AddRow({std::to_string(i + 1), std::to_string(v.key.x), std::to_string(v.key.y),
                   std::to_string(v.key.z), FixedText(c.x(), 3), FixedText(c.y(), 3),
                   FixedText(c.z(), 3), std::to_string(v.updates), std::to_string(v.flips),
                   h.ClassName(v.first_class), h.ClassName(v.last_class),
                   h.FusionOf(v.stage_run_id)});
  }
  return voxels.Text();
}

// Flips per class, then the most frequent (from, to) pairs.
std::string ClassTables(const RunHistory& h, const FlipSummary& s) {
  using A = Table::Align;
  std::string text = "\nflips per class (from: the fused class before a flip, to: after)\n";
  Table classes({{"class", A::kLeft}, {"from", A::kRight}, {"to", A::kRight}});
  for (const auto& [id, f] : RankedClasses(s)) {
    classes.AddRow({h.ClassName(id), std::to_string(f.from), std::to_string(f.to)});
  }
  text += classes.Text();
  const auto pairs = RankedPairs(s);
  text += "\nmost frequent flips (top " + std::to_string(std::min(kTopPairs, pairs.size())) +
          " of " + std::to_string(pairs.size()) + ")\n";
  Table top_pairs({{"from", A::kLeft}, {"to", A::kLeft}, {"flips", A::kRight}});
  for (size_t i = 0; i < std::min(kTopPairs, pairs.size()); ++i) {
    top_pairs.AddRow({h.ClassName(pairs[i].first.first), h.ClassName(pairs[i].first.second),
                      std::to_string(pairs[i].second)});
  }
  return text + top_pairs.Text();
}

// Voxels, updates and flips per fusion mode of the fuse runs.
std::string ModesTable(const FlipSummary& s) {
  using A = Table::Align;
  Table modes({{"fusion", A::kLeft},
               {"fuse_runs", A::kLeft},
               {"voxels", A::kRight},
               {"updates", A::kRight},
               {"flipped_voxels", A::kRight},
               {"flips", A::kRight},
               {"flips_per_voxel", A::kRight}});
  for (const ModeFlips& m : s.modes) {
    modes.AddRow({m.fusion, RunsText(m.stage_runs), std::to_string(m.voxels),
                  std::to_string(m.updates), std::to_string(m.flipped_voxels),
                  std::to_string(m.flips),
                  m.voxels == 0 ? "-" : FixedText(static_cast<double>(m.flips) / m.voxels, 4)});
  }
  return modes.Text();
}

std::string TableText(const RunHistory& h, const FlipReport& r, const std::string& filter) {
  const FlipSummary& s = r.summary;
  std::string text = std::to_string(s.voxels) + " voxels" + filter + ", " +
                     std::to_string(s.updates) + " updates; " + std::to_string(s.flipped_voxels) +
                     " voxels flipped (" + Percent(s.flipped_voxels, s.voxels) + "), " +
                     std::to_string(s.flips) + " flips in all\n";
  if (r.top.empty()) return text + "no voxel's fused class ever changed\n";
  text += "\nvoxels by flips (top " + std::to_string(r.top.size()) + ")\n";
  text += TopVoxelsTable(h, r);
  text += ClassTables(h, s);
  text += "\nper fusion mode (the fuse run's --fusion)\n";
  return text + ModesTable(s);
}

std::string CsvText(const RunHistory& h, const FlipReport& r) {
  std::string text = CsvLine({"rank", "key_x", "key_y", "key_z", "x", "y", "z", "updates", "flips",
                              "first_class", "last_class", "fusion"});
  for (size_t i = 0; i < r.top.size(); ++i) {
    const VoxelFlips& v = r.top[i];
    const Eigen::Vector3d c = h.grid().Centre(v.key);
    text += CsvLine({std::to_string(i + 1), std::to_string(v.key.x), std::to_string(v.key.y),
                     std::to_string(v.key.z), FixedText(c.x(), kMetres), FixedText(c.y(), kMetres),
                     FixedText(c.z(), kMetres), std::to_string(v.updates), std::to_string(v.flips),
                     h.ClassName(v.first_class), h.ClassName(v.last_class),
                     h.FusionOf(v.stage_run_id)});
  }
  return text;
}

Json ClassJson(const RunHistory& h, const std::optional<int>& id) {
  return id ? Json(h.ClassName(id)) : Json(nullptr);
}

std::string JsonText(const RunHistory& h, const FlipReport& r, const FlipsOptions& options) {
  const FlipSummary& s = r.summary;
  Json j;
  j["class"] = options.class_name.empty() ? Json(nullptr) : Json(options.class_name);
  j["top"] = options.top;
  j["totals"] = {{"voxels", s.voxels},
                 {"updates", s.updates},
                 {"flipped_voxels", s.flipped_voxels},
                 {"flips", s.flips}};
  j["voxels"] = Json::array();
  for (const VoxelFlips& v : r.top) {
    const Eigen::Vector3d c = h.grid().Centre(v.key);
    j["voxels"].push_back(
        {{"key", {v.key.x, v.key.y, v.key.z}},
         {"centre",
          {FixedValue(c.x(), kMetres), FixedValue(c.y(), kMetres), FixedValue(c.z(), kMetres)}},
         {"updates", v.updates},
         {"flips", v.flips},
         {"first_class", ClassJson(h, v.first_class)},
         {"last_class", ClassJson(h, v.last_class)},
         {"fuse_run", v.stage_run_id},
         {"fusion", h.FusionOf(v.stage_run_id)}});
  }
  j["classes"] = Json::array();
  for (const auto& [id, f] : RankedClasses(s)) {
    j["classes"].push_back(
        {{"class", h.ClassName(id)}, {"id", id}, {"from", f.from}, {"to", f.to}});
  }
  j["pairs"] = Json::array();
  for (const auto& [pair, n] : RankedPairs(s)) {
    j["pairs"].push_back(
        {{"from", h.ClassName(pair.first)}, {"to", h.ClassName(pair.second)}, {"flips", n}});
  }
  j["modes"] = Json::array();
  for (const ModeFlips& m : s.modes) {
    j["modes"].push_back({{"fusion", m.fusion},
                          {"fuse_runs", m.stage_runs},
                          {"voxels", m.voxels},
                          {"updates", m.updates},
                          {"flipped_voxels", m.flipped_voxels},
                          {"flips", m.flips}});
  }
  return j.dump(2) + "\n";
}

}  // namespace

std::string RunFlips(const FlipsOptions& options, app::StageContext& ctx) {
  const RunHistory h = RunHistory::Open(*ctx.db, ctx.run_dir);
  FlipQuery query;
  query.top = static_cast<size_t>(options.top);
  if (!options.class_name.empty()) query.ever_class = h.ClassId(options.class_name, "--class");
  const FlipReport report = ScanFlips(h.db(), query);
  if (query.ever_class && report.summary.voxels == 0) {
    throw Error(h.db_file(), "voxel_updates",
                "no voxel was ever fused to class '" + options.class_name + "'");
  }
  if (report.top.empty() && options.output != Format::kTable) {
    ctx.Log("no voxel's fused class ever changed");
  }
  const std::string filter =
      query.ever_class ? " ever fused to " + options.class_name : std::string();
  switch (options.output) {
    case Format::kCsv:
      return CsvText(h, report);
    case Format::kJson:
      return JsonText(h, report, options);
    case Format::kTable:
      break;
  }
  return TableText(h, report, filter);
}

}  // namespace semexp::stages
