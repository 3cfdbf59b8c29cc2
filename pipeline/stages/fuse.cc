#include "pipeline/stages/fuse.h"

#include <CLI/CLI.hpp>

#include <array>
#include <cstdio>

#include "pipeline/app/cli.h"
#include "pipeline/app/recorded_options.h"
#include "pipeline/app/stage.h"
#include "pipeline/cloud/cloud.h"
#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"
#include "pipeline/core/labels.h"
#include "pipeline/core/progress.h"
#include "pipeline/db/database.h"
#include "pipeline/db/voxel_updates.h"
#include "pipeline/io/flight.h"
#include "pipeline/io/pcd.h"
#include "pipeline/io/map_io.h"
#include "pipeline/io/map_log.h"
#include "pipeline/stages/map_choices.h"

namespace semexp::stages {

using namespace semexp::map;  // the algorithms this stage runs

namespace {

std::string SnapshotName(int iteration) {
  std::array<char, 32> name{};
  std::snprintf(name.data(), name.size(), "iter_%04d.ot", iteration);
  return name.data();
}

// One frame's semantic updates as voxel_updates rows (classes are ids: label - 1).
void InsertUpdates(db::Database& database, int64_t stage_run_id, const io::FlightFrame& frame,
                   const std::vector<VoxelUpdate>& updates) {
  std::vector<db::VoxelUpdateRow> rows;
  rows.reserve(updates.size());
  for (const VoxelUpdate& u : updates) {
    db::VoxelUpdateRow row;
    row.key = {static_cast<int>(u.key[0]), static_cast<int>(u.key[1]), static_cast<int>(u.key[2])};
    row.observed_class = u.observed_label - 1;
    row.observed_conf = static_cast<double>(u.observed_confidence);
    row.fused_class = u.fused_label - 1;
    row.fused_conf = static_cast<double>(u.fused_confidence);
    row.visits = static_cast<int>(u.visits);
    row.occupancy = static_cast<double>(u.occupancy);
    rows.push_back(row);
  }
  db::InsertVoxelUpdates(database, stage_run_id, frame.timestamp, frame.iteration, rows);
}

}  // namespace

void AddFuseOptions(CLI::App& cli, FuseOptions& opts) {
  IntegratorOptions& o = opts.integrator;
  app::AddChoice(cli, "--fusion", o.fusion, kFusionNames, "Semantic fusion: max | bayes");
  cli.add_option("--resolution", o.resolution, "Voxel edge in metres");
  cli.add_option("--prob-hit", o.prob_hit, "Occupancy update of a surface voxel");
  cli.add_option("--prob-miss", o.prob_miss, "Occupancy update of a voxel a ray passes");
  cli.add_option("--clamp-min", o.clamp_min, "Lower occupancy clamp");
  cli.add_option("--clamp-max", o.clamp_max, "Upper occupancy clamp");
  cli.add_option("--occupancy-threshold", o.occupancy_threshold, "Occupied above this probability");
  cli.add_option("--max-range", o.max_range, "Points farther than this (m) are not surfaces");
  cli.add_option("--carve-range", o.carve_range, "Free space is carved up to this distance (m)");
  cli.add_option("--carve-far-points", o.carve_far_points,
                 "Rays of points beyond max-range carve free space (true|false)");
  cli.add_option("--max-penalty", o.max_penalty, "Max fusion: confidence factor on disagreement");
  cli.add_option("--bayes-floor", o.bayes_floor, "Bayes fusion: smallest per-class factor");
  cli.add_option("--visits-reset", o.visits_reset,
                 "The authors' bug: visits go back to 0 when a voxel sees its class again");
  cli.add_option("--threads", o.threads,
                 "Ray-tracing threads per frame (1-16; the map is identical for any count)");
  cli.add_option("--snapshot-every", opts.snapshot_every,
                 "Snapshot every N iterations (and after the last)");
  cli.add_option("--history", opts.history, "Record voxel updates in run.db (true|false)");
  cli.add_option("--keep-clouds", opts.keep_clouds,
                 "Keep RUN/clouds after a successful fuse (true|false; false removes them: "
                 "later stages read map/changes.log)");
  app::AddChoice(cli, "--compat", opts.compat, kCompatNames,
                 "none | seed-code (the authors' map: carve 3 m, far points ignored)");
}

FuseOptions RecordedFuseOptions(db::Database& database, const fs::path& run_dir) {
  const std::optional<app::RecordedOptions> recorded = app::RecordedOptionsJson(database, "fuse");
  Require(recorded.has_value(), (run_dir / "run.db").string(), "stage_runs",
          "no successful semexp-fuse run recorded (run semexp-fuse first)");
  FuseOptions options;
  CLI::App cli;
  AddFuseOptions(cli, options);
  app::ParseRecordedOptions(*recorded, cli, run_dir / "run.db", "fuse");
  try {
    options.Check();
  } catch (const UsageError& e) {
    throw Error((run_dir / "run.db").string(), app::OptionsField(*recorded),
                "recorded " + e.field() + ": " + e.message());
  }
  return options;
}

void FuseOptions::Check() {
  ApplyCompat(compat, integrator);
  if (snapshot_every < 1) throw UsageError("--snapshot-every", "expected >= 1");
  integrator.Check();
}

namespace {

// Integrates every cloud in flight order into `tree`, writing each frame's changes to `log`, its
// semantic updates to run.db (options.history) and the snapshots into `snapshots`.
void IntegrateFrames(const FuseOptions& options, const io::Flight& flight, SemanticOcTree& tree,
                     io::MapLogWriter& log, const fs::path& snapshots, app::StageContext& ctx) {
  Integrator integrator(tree, options.integrator);
  std::vector<VoxelUpdate> updates;
  std::vector<NodeChange> changes;
  cloud::AnnotatedCloud cloud;  // reused: fresh memory per frame costs more than the read
  Progress progress("fuse", flight.frames.size(), ctx.progress);
  for (size_t i = 0; i < flight.frames.size(); ++i) {
    const io::FlightFrame& frame = flight.frames[i];
    const fs::path cloud_path = io::CloudPath(ctx.run_dir, frame.timestamp);
    io::ReadCloud(cloud_path, cloud);
    updates.clear();
    changes.clear();
    try {
      integrator.Integrate(cloud, options.history ? &updates : nullptr, &changes);
    } catch (const Error& e) {
      throw Error(cloud_path.string(), e.field(), e.message());
    }
    log.Write(static_cast<uint32_t>(i), frame.timestamp, frame.iteration, changes);
    if (options.history) InsertUpdates(*ctx.db, ctx.run->id(), frame, updates);
    ctx.run->AddArtifact(db::Role::kIn, cloud_path);
    const bool last = i + 1 == flight.frames.size();
    const bool last_of_iteration = last || flight.frames[i + 1].iteration != frame.iteration;
    if (last_of_iteration && (frame.iteration % options.snapshot_every == 0 || last)) {
      io::WriteSemanticTree(tree, snapshots / SnapshotName(frame.iteration));
    }
    progress.Tick();
  }
  progress.Done();
  log.Finish();
}

}  // namespace

void RunFuse(FuseOptions options, app::StageContext& ctx) {
  const io::Flight flight = io::ReadFlight(ctx.run_dir / "flight");
  const LabelSet labels = LabelSet::LoadNamed(flight.label_set);
  options.integrator.num_classes = static_cast<int>(labels.size());
  options.integrator.Check();
  const fs::path clouds_dir = ctx.run_dir / "clouds";
  Require(fs::is_directory(clouds_dir), clouds_dir.string(), "",
          "not found (run semexp-annotate first)");

  // A previous fuse's history is replaced only when this one succeeds.
  const int64_t run_id = ctx.run->id();
  struct HistoryGuard {
    db::Database& db;
    int64_t run_id;
    bool keep = false;
    ~HistoryGuard() {
      if (keep) return;
      try {
        db::DeleteVoxelUpdatesOf(db, run_id);
      } catch (...) {  // the stage is failing already; its run row says so
      }
    }
  } guard{*ctx.db, run_id};

  StagingDir staging(ctx.run_dir / "map");
  const fs::path snapshots = staging.path() / "snapshots";
  EnsureWritableDir(snapshots);
  SemanticOcTree tree(options.integrator.resolution);
  io::MapLogWriter log(staging.path() / "changes.log", io::MapLogHeader::From(options.integrator));
  IntegrateFrames(options, flight, tree, log, snapshots, ctx);

  io::WriteSemanticTree(tree, staging.path() / "map.ot");
  io::WriteOccupancyBinary(tree, staging.path() / "map.bt");
  io::WriteClassColorTree(tree, labels, staging.path() / "map_color.ot");
  // explore_final.ot is semexp-explore's (the loop's own map, which this one must reproduce):
  // replacing map/ keeps it.
  const fs::path explore_final = ctx.run_dir / "map" / "explore_final.ot";
  if (fs::exists(explore_final)) fs::copy_file(explore_final, staging.path() / "explore_final.ot");
  staging.Commit();
  ctx.run->AddArtifact(db::Role::kIn, ctx.run_dir / "flight" / "flight.yaml");
  for (const char* name : {"map.ot", "map.bt", "map_color.ot", "changes.log"}) {
    ctx.run->AddArtifact(db::Role::kOut, ctx.run_dir / "map" / name);
  }
  ctx.run->AddOutputsUnder(ctx.run_dir / "map" / "snapshots");

  db::DeleteVoxelUpdatesExcept(*ctx.db, run_id);
  guard.keep = true;
  // The clouds are an intermediate once the map and its log are published (a rerun of fuse
  // re-makes them with semexp-annotate first).
  if (!options.keep_clouds) fs::remove_all(clouds_dir);
  ctx.Log("fused " + std::to_string(flight.frames.size()) + " frames into " +
          (ctx.run_dir / "map" / "map.ot").string() + " (" + std::to_string(tree.size()) +
          " nodes" + (options.keep_clouds ? ")" : "; clouds removed)"));
}

}  // namespace semexp::stages
