#include "pipeline/stages/metrics.h"

#include <array>
#include <cstdio>
#include <functional>
#include <memory>
#include <set>

#include "pipeline/app/stage.h"
#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"
#include "pipeline/core/labels.h"
#include "pipeline/core/progress.h"
#include "pipeline/db/database.h"
#include "pipeline/db/metrics.h"
#include "pipeline/io/flight.h"
#include "pipeline/io/run_layout.h"
#include "pipeline/map/semantic_octree.h"
#include "pipeline/stages/run_map_states.h"

namespace semexp::stages {

using namespace semexp::metrics;  // the algorithms this stage runs

namespace {

// One iteration's map state, measured.
struct IterationResult {
  int iteration = 0;
  double coverage_bounds = 0;
  std::optional<double> coverage_box;  // of the world's coverage_box, when it declares one
  MapMetrics metrics;
};

// Exact text of a double (round-trips), or "" for nullopt.
std::string Num(std::optional<double> v) {
  if (!v) return "";
  std::array<char, 32> s{};
  std::snprintf(s.data(), s.size(), "%.17g", *v);
  return s.data();
}

std::string ClassName(const LabelSet& labels, int id) {
  return labels.Contains(id) ? labels.at(id).name : std::to_string(id);
}

void WriteCsvs(const fs::path& dir, const std::vector<IterationResult>& results,
               const std::set<int>& classes, const world::World* world, const LabelSet& labels) {
  std::string it =
      "iteration,coverage_bounds,coverage_observable,free,occupied_unlabelled,"
      "occupied_low_conf,occupied_high_conf,unknown,label_accuracy,coverage_box,ece\n";
  std::string cl = "iteration,class_id,class_name,occupied_voxels,iou\n";
  std::string ob =
      "iteration,object_id,name,class_id,surface_voxels,occupied_with_class,detected,"
      "sufficiently_labelled\n";
  for (const IterationResult& r : results) {
    const MapMetrics& m = r.metrics;
    const std::string i = std::to_string(r.iteration) + ",";
    it += i + Num(r.coverage_bounds) + "," + Num(m.coverage_observable) + "," +
          std::to_string(m.counts.free) + "," + std::to_string(m.counts.occupied_unlabelled) + "," +
          std::to_string(m.counts.occupied_low_confidence) + "," +
          std::to_string(m.counts.occupied_high_confidence) + "," +
          std::to_string(m.counts.unknown) + "," + Num(m.label_accuracy) + "," +
          Num(r.coverage_box) + "," + Num(m.ece) + "\n";
    for (int c : classes) {
      const auto found = m.classes.find(c);
      const ClassMetrics cm = found == m.classes.end() ? ClassMetrics{} : found->second;
      cl += i + std::to_string(c) + "," + ClassName(labels, c) + "," +
            std::to_string(cm.occupied_voxels) + "," + Num(world ? cm.iou : std::nullopt) + "\n";
    }
    for (size_t o = 0; o < m.objects.size(); ++o) {
      const ObjectMetrics& om = m.objects[o];
      ob += i + std::to_string(world->objects[o].instance_id) + "," + world->objects[o].name + "," +
            std::to_string(world->objects[o].class_id) + "," + std::to_string(om.surface_voxels) +
            "," + std::to_string(om.occupied_with_class) + "," + (om.detected ? "1" : "0") + "," +
            (om.sufficiently_labelled ? "1" : "0") + "\n";
    }
  }
  WriteFileAtomic(dir / "iterations.csv", it);
  WriteFileAtomic(dir / "classes.csv", cl);
  WriteFileAtomic(dir / "objects.csv", ob);
}

// The final map's calibration.csv and sufficiency.csv (schemas/options.md, "semexp-metrics").
void WriteFinalCsvs(const fs::path& dir, const Calibration& calibration,
                    const std::vector<SufficiencyCell>& grid) {
  std::string cal = "bin,confidence_low,confidence_high,voxels,mean_confidence,accuracy\n";
  for (size_t b = 0; b < calibration.size(); ++b) {
    const CalibrationBin& bin = calibration[b];
    const double n = static_cast<double>(bin.voxels);
    cal += std::to_string(b) + "," + Num(static_cast<double>(b) / kCalibrationBins) + "," +
           Num(static_cast<double>(b + 1) / kCalibrationBins) + "," + std::to_string(bin.voxels) +
           "," + Num(bin.voxels > 0 ? std::optional(bin.confidence_sum / n) : std::nullopt) + "," +
           Num(bin.voxels > 0 ? std::optional(static_cast<double>(bin.correct) / n) : std::nullopt) +
           "\n";
  }
  std::string suf = "confidence_threshold,visits_threshold,sufficiently_labelled\n";
  for (const SufficiencyCell& c : grid) {
    suf += Num(c.confidence) + "," + std::to_string(c.visits) + "," +
           std::to_string(c.sufficiently_labelled) + "\n";
  }
  WriteFileAtomic(dir / "calibration.csv", cal);
  WriteFileAtomic(dir / "sufficiency.csv", suf);
}

// The measured iterations as run.db's metrics tables (written by db::ReplaceMetrics in one
// transaction).
db::MetricsTables MetricsRows(const std::vector<IterationResult>& results,
                              const std::set<int>& classes, const world::World* world,
                              const GroundTruth& gt) {
  db::MetricsTables t;
  if (world != nullptr) {
    for (size_t o = 0; o < world->objects.size(); ++o) {
      const world::Object& obj = world->objects[o];
      t.objects.push_back({obj.instance_id, obj.name, obj.class_id, obj.class_name,
                           static_cast<int64_t>(gt.object_surface_voxels[o])});
    }
  }
  for (const IterationResult& r : results) {
    const MapMetrics& m = r.metrics;
    t.iterations.push_back({r.iteration, r.coverage_bounds, m.coverage_observable,
                            static_cast<int64_t>(m.counts.free),
                            static_cast<int64_t>(m.counts.occupied_unlabelled),
                            static_cast<int64_t>(m.counts.occupied_low_confidence),
                            static_cast<int64_t>(m.counts.occupied_high_confidence),
                            static_cast<int64_t>(m.counts.unknown), m.label_accuracy,
                            r.coverage_box, m.ece});
    for (int c : classes) {
      const auto found = m.classes.find(c);
      const ClassMetrics cm = found == m.classes.end() ? ClassMetrics{} : found->second;
      t.classes.push_back({r.iteration, c, static_cast<int64_t>(cm.occupied_voxels),
                           world ? cm.iou : std::nullopt});
    }
    for (size_t o = 0; o < m.objects.size(); ++o) {
      const ObjectMetrics& om = m.objects[o];
      t.object_rows.push_back({r.iteration, world->objects[o].instance_id,
                               static_cast<int64_t>(om.surface_voxels),
                               static_cast<int64_t>(om.occupied_with_class), om.detected,
                               om.sufficiently_labelled});
    }
  }
  if (!results.empty() && world != nullptr) {
    const Calibration& final_bins = results.back().metrics.calibration;
    for (size_t b = 0; b < final_bins.size(); ++b) {
      t.calibration.push_back({static_cast<int>(b), static_cast<int64_t>(final_bins[b].voxels),
                               final_bins[b].confidence_sum,
                               static_cast<int64_t>(final_bins[b].correct)});
    }
  }
  return t;
}

// The box coverage is measured over when there is no world: the final map's bounding box.
world::Aabb FinalMapBox(const fs::path& run_dir, const io::Flight& flight) {
  world::Aabb box;
  RunMapStates states(run_dir, flight);
  states.ForEachIteration([&](int, const map::SemanticOcTree& t) {
    if (t.getRoot() == nullptr) return;
    double x0, y0, z0, x1, y1, z1;
    t.getMetricMin(x0, y0, z0);
    t.getMetricMax(x1, y1, z1);
    box = world::Aabb();
    box.Extend({x0, y0, z0});
    box.Extend({x1, y1, z1});
  });
  return box;
}

// --world, else RUN/world.json when explore wrote one, else none (with a note of what that
// leaves out).
std::unique_ptr<world::World> LoadRunWorld(const MetricsOptions& options, const fs::path& path,
                                           app::StageContext& ctx) {
  if (!options.world.empty() || fs::exists(path)) {
    return std::make_unique<world::World>(world::LoadWorld(path));
  }
  ctx.Log("no world (" + path.string() +
          " not found): no ground truth; coverage is over the final map's bounding box, all of "
          "it counted observable; no objects, label accuracy or IoU");
  return nullptr;
}

// The number of iterations the map-state log will give: runs of consecutive frames of one
// iteration.
size_t CountIterations(const io::Flight& flight) {
  size_t iterations = 0;
  for (size_t i = 0; i < flight.frames.size(); ++i) {
    if (i == 0 || flight.frames[i].iteration != flight.frames[i - 1].iteration) ++iterations;
  }
  return iterations;
}

// Every iteration's map state measured; `classes` gains the world's classes and every class
// with occupied voxels on some state.
std::vector<IterationResult> MeasureIterations(const MetricsOptions& options, RunMapStates& states,
                                               size_t iterations, const GroundTruth& gt,
                                               const world::World* world, std::set<int>& classes,
                                               app::StageContext& ctx) {
  if (world != nullptr) {
    for (const world::Object& obj : world->objects) classes.insert(obj.class_id);
  }
  std::vector<IterationResult> results;
  Progress progress("metrics", iterations, ctx.progress);
  states.ForEachIteration([&](int iteration, const map::SemanticOcTree& t) {
    IterationResult r;
    r.iteration = iteration;
    r.metrics = Measure(t, gt, world, options.thresholds);
    r.coverage_bounds = r.metrics.counts.coverage();
    if (world != nullptr && world->coverage_box) {
      r.coverage_box =
          CountVoxels(t, *world->coverage_box, options.thresholds.confidence).coverage();
    }
    for (const auto& [c, cm] : r.metrics.classes) {
      if (cm.occupied_voxels > 0) classes.insert(c);
    }
    results.push_back(std::move(r));
    progress.Tick();
  });
  progress.Done();
  states.RequireEnd();
  return results;
}

// "measured N iterations: final coverage ...; D objects detected, S sufficiently labelled".
std::string Summary(const std::vector<IterationResult>& results, const world::World* world) {
  const IterationResult& last = results.back();
  uint64_t detected = 0;
  uint64_t sufficient = 0;
  for (const ObjectMetrics& om : last.metrics.objects) {
    detected += om.detected ? 1 : 0;
    sufficient += om.sufficiently_labelled ? 1 : 0;
  }
  std::array<char, 96> coverage{};
  std::snprintf(coverage.data(), coverage.size(), "%.1f %% (bounds), %.1f %% (observable)",
                100 * last.coverage_bounds, 100 * last.metrics.coverage_observable);
  std::string coverage_text = coverage.data();
  if (last.coverage_box) {
    std::snprintf(coverage.data(), coverage.size(), ", %.1f %%", 100 * *last.coverage_box);
    coverage_text += coverage.data() + (" (" + world->coverage_box_name + ")");
  }
  return "measured " + std::to_string(results.size()) + " iterations: final coverage " +
         coverage_text + "; " + std::to_string(detected) + " objects detected, " +
         std::to_string(sufficient) + " sufficiently labelled";
}

}  // namespace

void MetricsOptions::Check() const {
  if (!(thresholds.confidence >= 0 && thresholds.confidence <= 1)) {
    throw UsageError("--confidence-threshold", "expected a value in [0, 1]");
  }
  if (thresholds.visits < 1) throw UsageError("--visits-threshold", "expected >= 1");
  if (thresholds.min_detected_voxels < 1) {
    throw UsageError("--min-detected-voxels", "expected >= 1");
  }
}

void RunMetrics(const MetricsOptions& options, app::StageContext& ctx) {
  const io::RunLayout run(ctx.run_dir);
  Require(fs::is_directory(run.flight()), run.flight().string(), "",
          "not found (run semexp-explore or semexp-simulate first)");
  const io::Flight flight = io::ReadFlight(run.flight());
  Require(!flight.frames.empty(), run.flight().string(), "", "no frames");
  const LabelSet labels = LabelSet::LoadNamed(flight.label_set);
  // The map states are the run's fuse's (its map-state log), on its grid.
  RunMapStates states(ctx.run_dir, flight);
  const double resolution = states.header().resolution;
  const fs::path world_path = options.world.empty() ? run.world() : fs::path(options.world);
  const std::unique_ptr<world::World> world = LoadRunWorld(options, world_path, ctx);
  GroundTruth gt;
  if (world) {
    gt = BuildGroundTruth(*world, resolution);
  } else {
    gt.grid = VoxelGrid::Of(FinalMapBox(ctx.run_dir, flight), resolution);
  }

  std::set<int> classes;
  const std::vector<IterationResult> results =
      MeasureIterations(options, states, CountIterations(flight), gt, world.get(), classes, ctx);
  // "Sufficiently labelled" under the thresholds the sensitivity study covers.
  std::vector<SufficiencyCell> grid;
  if (world) {
    grid = SufficiencyGrid(states.tree(), gt, *world, kSufficiencyConfidences, kSufficiencyVisits,
                           options.thresholds.min_detected_voxels);
  }
  ctx.run->AddArtifact(db::Role::kIn, run.map().changes_log());
  ctx.run->AddArtifact(db::Role::kIn, run.flight_yaml());
  if (world) ctx.run->AddArtifact(db::Role::kIn, world_path);

  StagingDir staging(run.metrics().dir());
  WriteCsvs(staging.path(), results, classes, world.get(), labels);
  if (world) WriteFinalCsvs(staging.path(), results.back().metrics.calibration, grid);
  db::MetricsTables tables = MetricsRows(results, classes, world.get(), gt);
  for (const SufficiencyCell& c : grid) {
    tables.sufficiency.push_back(
        {c.confidence, c.visits, static_cast<int64_t>(c.sufficiently_labelled)});
  }
  db::ReplaceMetrics(*ctx.db, ctx.run->id(), tables);
  staging.Commit();
  for (const char* name :
       {"iterations.csv", "classes.csv", "objects.csv", "calibration.csv", "sufficiency.csv"}) {
    const fs::path file = run.metrics().dir() / name;
    if (fs::exists(file)) ctx.run->AddArtifact(db::Role::kOut, file);
  }
  ctx.Log(Summary(results, world.get()));
}

}  // namespace semexp::stages
