#include "pipeline/stages/fuse.h"

#include <CLI/CLI.hpp>

#include "pipeline/app/cli.h"
#include "pipeline/app/recorded_options.h"
#include "pipeline/app/stage.h"
#include "pipeline/cloud/cloud.h"
#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"
#include "pipeline/core/labels.h"
#include "pipeline/core/progress.h"
#include "pipeline/db/database.h"
#include "pipeline/io/flight.h"
#include "pipeline/io/pcd.h"
#include "pipeline/io/run_layout.h"
#include "pipeline/stages/fused_map.h"
#include "pipeline/stages/map_choices.h"

namespace semexp::stages {

using namespace semexp::map;  // the algorithms this stage runs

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
  cli.add_option("--snapshot-every", opts.published.snapshot_every,
                 "Snapshot every N iterations (and after the last)");
  cli.add_option("--history", opts.published.history, "Record voxel updates in run.db (true|false)");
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
  if (published.snapshot_every < 1) throw UsageError("--snapshot-every", "expected >= 1");
  integrator.Check();
}

namespace {

// Integrates every cloud in flight order into the published map.
void IntegrateFrames(const FuseOptions& options, const io::Flight& flight, SemanticOcTree& tree,
                     FusedMapPublisher& published, app::StageContext& ctx) {
  Integrator integrator(tree, options.integrator);
  cloud::AnnotatedCloud cloud;  // reused: fresh memory per frame costs more than the read
  Progress progress("fuse", flight.frames.size(), ctx.progress);
  for (size_t i = 0; i < flight.frames.size(); ++i) {
    const io::FlightFrame& frame = flight.frames[i];
    const fs::path cloud_path = io::CloudPath(ctx.run_dir, frame.timestamp);
    io::ReadCloud(cloud_path, cloud);
    published.Fuse(integrator, cloud, static_cast<uint32_t>(i), frame, cloud_path);
    ctx.run->AddArtifact(db::Role::kIn, cloud_path);
    progress.Tick();
  }
  progress.Done();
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

  SemanticOcTree tree(options.integrator.resolution);
  FusedMapPublisher published(tree, options.integrator, options.published, ctx);
  IntegrateFrames(options, flight, tree, published, ctx);
  // explore_final.ot is semexp-explore's (the loop's own map, which this one must reproduce):
  // replacing map/ keeps it.
  published.Commit(labels, io::RunLayout(ctx.run_dir).map().explore_final_ot());
  ctx.run->AddArtifact(db::Role::kIn, ctx.run_dir / "flight" / "flight.yaml");
  // The clouds are an intermediate once the map and its log are published (a rerun of fuse
  // re-makes them with semexp-annotate first).
  if (!options.keep_clouds) fs::remove_all(clouds_dir);
  ctx.Log("fused " + std::to_string(flight.frames.size()) + " frames into " +
          (ctx.run_dir / "map" / "map.ot").string() + " (" + std::to_string(tree.size()) +
          " nodes" + (options.keep_clouds ? ")" : "; clouds removed)"));
}

}  // namespace semexp::stages
