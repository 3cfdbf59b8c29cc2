// semexp-audit voxel: one voxel's recorded updates as a table, CSV or JSON (schemas/audit.md).
#include <nlohmann/json.hpp>

#include <set>

#include "pipeline/app/stage.h"
#include "pipeline/audit/history.h"
#include "pipeline/audit/history_plot.h"
#include "pipeline/audit/truth.h"
#include "pipeline/audit/voxel.h"
#include "pipeline/core/error.h"
#include "pipeline/io/run_layout.h"
#include "pipeline/stages/audit.h"

namespace semexp::stages {

using namespace semexp::audit;
namespace {

using Json = nlohmann::ordered_json;  // keys in the documented order

constexpr int kMetres = 4;  // decimals of positions and distances (0.1 mm)

std::string PointText(const Eigen::Vector3d& p, int decimals) {
  return "(" + FixedText(p.x(), decimals) + ", " + FixedText(p.y(), decimals) + ", " +
         FixedText(p.z(), decimals) + ")";
}

// The "voxel K at (x, y, z)" of messages and titles.
std::string VoxelText(const MapGrid& grid, const VoxelKey& key) {
  return key.Text() + " at " + PointText(grid.Centre(key), 3);
}

// The error for a voxel without updates, naming the nearest one that has some.
[[noreturn]] void NoUpdates(const RunHistory& h, const VoxelKey& key, const std::string& option) {
  const HistoryExtent extent = ReadHistoryExtent(h.db(), key);
  std::string why = extent.Contains(key)
                        ? "no recorded update of voxel " + VoxelText(h.grid(), key) +
                              " (free space, an unlabelled surface or never observed)"
                        : "voxel " + VoxelText(h.grid(), key) +
                              " lies outside the map's bounds (the box of the recorded voxels, "
                              "keys " +
                              extent.min.Text() + " to " + extent.max.Text() + ", " +
                              PointText(h.grid().Centre(extent.min), 3) + " to " +
                              PointText(h.grid().Centre(extent.max), 3) + " m)";
  if (extent.nearest) {
    const double d = (h.grid().Centre(*extent.nearest) - h.grid().Centre(key)).norm();
    why += "; nearest voxel with updates: --key " + extent.nearest->Text() + " at " +
           PointText(h.grid().Centre(*extent.nearest), 3) + ", " + FixedText(d, 2) + " m away";
  }
  throw Error(h.db_file(), option, why);
}

struct Row {
  const Observation* o = nullptr;
  std::optional<double> distance;
  bool flip = false;
};

// The ground truth as one cell ("chair+floor", "none"; "" without a world).
std::string TruthCell(const VoxelTruth* truth) {
  if (truth == nullptr) return "";
  std::set<std::string> classes;
  for (const world::Object* o : truth->surface_of) classes.insert(o->class_name);
  std::string text;
  for (const std::string& c : classes) text += (text.empty() ? "" : "+") + c;
  return text.empty() ? "none" : text;
}

std::string TruthLine(const VoxelTruth* truth, const std::string& world_hint) {
  if (truth == nullptr) return "ground truth: unknown (" + world_hint + ")";
  if (!truth->in_bounds) return "ground truth: none (outside the world's bounds)";
  if (truth->surface_of.empty()) {
    return truth->inside != nullptr ? "ground truth: none (inside " + truth->inside->name + ")"
                                    : "ground truth: none (free space)";
  }
  std::string text = "ground truth: surface of";
  for (size_t i = 0; i < truth->surface_of.size(); ++i) {
    const world::Object* o = truth->surface_of[i];
    text += (i == 0 ? " " : ", ") + o->name + " (" + o->class_name + ")";
  }
  return text;
}

std::string TableText(const RunHistory& h, const VoxelKey& key, const std::vector<Row>& rows,
                      const VoxelTruth* truth, const std::string& runs,
                      const std::string& world_hint) {
  std::string text = "voxel " + VoxelText(h.grid(), key) + " m, resolution " +
                     FloatText(h.grid().resolution()) + " m: " + std::to_string(rows.size()) +
                     " updates (" + runs + ")\n" + TruthLine(truth, world_hint) + "\n";
  using A = Table::Align;
  Table table({{"frame", A::kLeft},
               {"iteration", A::kRight},
               {"camera_x", A::kRight},
               {"camera_y", A::kRight},
               {"camera_z", A::kRight},
               {"distance", A::kRight},
               {"observed", A::kLeft},
               {"obs_conf", A::kRight},
               {"fused", A::kLeft},
               {"fused_conf", A::kRight},
               {"visits", A::kRight},
               {"occupancy", A::kRight},
               {"flip", A::kLeft}});
  for (const Row& r : rows) {
    const Observation& o = *r.o;
    auto cam = [&](int a) { return o.camera_W ? FixedText((*o.camera_W)[a], 2) : "-"; };
    table.AddRow({o.frame, std::to_string(o.iteration), cam(0), cam(1), cam(2),
                  r.distance ? FixedText(*r.distance, 2) : "-",
                  o.observed_class ? h.ClassName(o.observed_class) : "-",
                  FixedText(o.observed_confidence, 3),
                  o.fused_class ? h.ClassName(o.fused_class) : "-",
                  FixedText(o.fused_confidence, 3), std::to_string(o.visits),
                  FixedText(o.occupancy, 3), r.flip ? "*" : ""});
  }
  return text + table.Text();
}

std::string CsvText(const RunHistory& h, const std::vector<Row>& rows, const VoxelTruth* truth) {
  std::string text = CsvLine({"frame", "iteration", "camera_x", "camera_y", "camera_z", "distance",
                              "observed_class", "observed_confidence", "fused_class",
                              "fused_confidence", "visits", "occupancy", "flip", "ground_truth"});
  const std::string gt = TruthCell(truth);
  for (const Row& r : rows) {
    const Observation& o = *r.o;
    auto cam = [&](int a) { return o.camera_W ? FixedText((*o.camera_W)[a], kMetres) : ""; };
    text +=
        CsvLine({o.frame, std::to_string(o.iteration), cam(0), cam(1), cam(2),
                 r.distance ? FixedText(*r.distance, kMetres) : "", h.ClassName(o.observed_class),
                 o.observed_class ? FloatText(o.observed_confidence) : "",
                 h.ClassName(o.fused_class), o.fused_class ? FloatText(o.fused_confidence) : "",
                 std::to_string(o.visits), FloatText(o.occupancy), r.flip ? "1" : "0", gt});
  }
  return text;
}

Json PointJson(const Eigen::Vector3d& p) {
  return {FixedValue(p.x(), kMetres), FixedValue(p.y(), kMetres), FixedValue(p.z(), kMetres)};
}

Json ClassJson(const RunHistory& h, const std::optional<int>& id) {
  return id ? Json(h.ClassName(id)) : Json(nullptr);
}

std::string JsonText(const RunHistory& h, const VoxelKey& key, const std::vector<Row>& rows,
                     const VoxelTruth* truth, const std::set<int64_t>& runs) {
  Json j;
  j["key"] = {key.x, key.y, key.z};
  j["centre"] = PointJson(h.grid().Centre(key));
  j["resolution"] = FloatValue(h.grid().resolution());
  j["fuse_runs"] = Json::array();
  for (int64_t run : runs) j["fuse_runs"].push_back({{"id", run}, {"fusion", h.FusionOf(run)}});
  if (truth == nullptr) {
    j["ground_truth"] = nullptr;
  } else {
    Json gt;
    gt["in_bounds"] = truth->in_bounds;
    gt["classes"] = Json::array();
    gt["objects"] = Json::array();
    std::set<std::string> classes;
    for (const world::Object* o : truth->surface_of) {
      classes.insert(o->class_name);
      gt["objects"].push_back({{"name", o->name}, {"class", o->class_name}});
    }
    for (const std::string& c : classes) gt["classes"].push_back(c);
    gt["inside"] = truth->inside != nullptr ? Json(truth->inside->name) : Json(nullptr);
    j["ground_truth"] = gt;
  }
  Json obs = Json::array();
  for (const Row& r : rows) {
    const Observation& o = *r.o;
    Json e;
    e["frame"] = o.frame;
    e["iteration"] = o.iteration;
    e["camera"] = o.camera_W ? PointJson(*o.camera_W) : Json(nullptr);
    e["distance"] = r.distance ? Json(FixedValue(*r.distance, kMetres)) : nullptr;
    e["observed_class"] = ClassJson(h, o.observed_class);
    e["observed_confidence"] = FloatValue(o.observed_confidence);
    e["fused_class"] = ClassJson(h, o.fused_class);
    e["fused_confidence"] = FloatValue(o.fused_confidence);
    e["visits"] = o.visits;
    e["occupancy"] = FloatValue(o.occupancy);
    e["flip"] = r.flip;
    e["fuse_run"] = o.stage_run_id;
    obs.push_back(std::move(e));
  }
  j["observations"] = std::move(obs);
  return j.dump(2) + "\n";
}

void WriteHistoryPlot(const RunHistory& h, const VoxelOptions& options, const VoxelKey& key,
                      const std::vector<Observation>& history, app::StageContext& ctx) {
  const std::filesystem::path file(options.plot);
  const std::filesystem::path dir =
      file.parent_path().empty() ? std::filesystem::path(".") : file.parent_path();
  std::vector<std::string> names;
  for (const Observation& o : history) names.push_back(h.ClassName(o.fused_class));
  const std::string stem = file.stem().string();
  plot::WritePlot(dir, HistoryPlot(stem, VoxelText(h.grid(), key), history, names));
  for (const std::string& f : plot::PlotFiles(stem)) ctx.run->AddArtifact(db::Role::kOut, dir / f);
  ctx.Log("plotted voxel " + key.Text() + " into " + (dir / stem).string() +
          ".{png,svg,pdf,dat,gp}");
}

}  // namespace

std::string RunVoxel(const VoxelOptions& options, app::StageContext& ctx) {
  const RunHistory h = RunHistory::Open(*ctx.db, ctx.run_dir);
  const std::string option = options.point ? "--at" : "--key";
  VoxelKey key;
  if (options.point) {
    const std::optional<VoxelKey> k = h.grid().KeyOf(*options.point);
    if (!k) {
      throw Error(h.db_file(), option,
                  "point " + PointText(*options.point, 3) +
                      " lies outside the map's extent (OctoMap keys at resolution " +
                      FloatText(h.grid().resolution()) + " m)");
    }
    key = *k;
  } else {
    key = *options.voxel;
  }
  std::vector<Observation> history = ReadVoxelHistory(h.db(), key);
  if (history.empty()) NoUpdates(h, key, option);

  const Eigen::Vector3d centre = h.grid().Centre(key);
  std::vector<Row> rows;
  rows.reserve(history.size());
  std::set<int64_t> runs;
  for (size_t i = 0; i < history.size(); ++i) {
    Observation& o = history[i];
    if (!o.camera_W) o.camera_W = h.FlightCamera(o.frame);
    runs.insert(o.stage_run_id);
    Row r{&o, std::nullopt, IsFlip(history, i)};
    if (o.camera_W) r.distance = (*o.camera_W - centre).norm();
    rows.push_back(r);
  }
  std::string run_text;
  for (int64_t run : runs) {
    run_text += (run_text.empty() ? "fuse run " : ", ") + std::to_string(run) + ": " +
                h.FusionOf(run) + " fusion";
  }

  const std::unique_ptr<world::World> world =
      LoadRunWorld(options.world, ctx.run_dir, h.labels().name());
  std::optional<VoxelTruth> truth;
  if (world) {
    truth = TruthAt(*world, h.grid(), key);
    ctx.run->AddArtifact(db::Role::kIn, world->file);
  }
  const VoxelTruth* t = truth ? &*truth : nullptr;
  const std::string hint = "no " + io::RunLayout(ctx.run_dir).world().string() + "; give --world";

  if (!options.plot.empty()) WriteHistoryPlot(h, options, key, history, ctx);
  switch (options.output) {
    case Format::kCsv:
      return CsvText(h, rows, t);
    case Format::kJson:
      return JsonText(h, key, rows, t, runs);
    case Format::kTable:
      break;
  }
  return TableText(h, key, rows, t, run_text, hint);
}

}  // namespace semexp::stages
