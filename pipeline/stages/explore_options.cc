#include "pipeline/stages/explore_options.h"

#include <CLI/CLI.hpp>

#include <cmath>
#include <numbers>
#include <optional>

#include "pipeline/app/cli.h"
#include "pipeline/app/recorded_options.h"
#include "pipeline/core/error.h"
#include "pipeline/db/database.h"
#include "pipeline/io/run_layout.h"
#include "pipeline/stages/map_choices.h"

namespace semexp::stages {

using namespace semexp::planner;  // the options' parsers

void ExploreOptions::Check() {
  if (world.empty()) throw UsageError("--world", "is required");
  if (!ParseUtility(utility)) {
    throw UsageError("--utility",
                     "unknown utility '" + utility +
                         "' (volumetric, pure_entropy, average_entropy, "
                         "occlusion_aware, unobserved_voxels, svv, svoi, svoi_person)");
  }
  if (iterations < 0) throw UsageError("--iterations", "expected >= 0");
  if (spin_steps < 1) throw UsageError("--spin-steps", "expected >= 1");
  if (spin_levels < 1 || spin_levels > 10) throw UsageError("--spin-levels", "expected 1 to 10");
  if (!(spin_low >= 0) || !std::isfinite(spin_low)) throw UsageError("--spin-low", "expected >= 0 m");
  if (!std::isfinite(spin_shift)) throw UsageError("--spin-shift", "expected a number (m)");
  if (width <= 0 || height <= 0) throw UsageError("--width", "expected a positive image size");
  if (!(hfov_deg > 0 && hfov_deg < 180)) throw UsageError("--hfov", "expected 0 < hfov < 180");
  if (!(clip_near > 0 && clip_far > clip_near && clip_far * 5000 <= 65535)) {
    throw UsageError("--clip-far", "expected 0 < clip-near < clip-far <= 13.1");
  }
  if (!(frame_period > 0)) throw UsageError("--frame-period", "expected > 0");
  if (!(sense_rate > 0 && sense_rate <= 100)) {
    throw UsageError("--sense-rate", "expected 0 < rate <= 100 (Hz)");
  }
  if (!(flight_speed > 0)) throw UsageError("--flight-speed", "expected > 0 (m/s)");
  if (!(yaw_rate > 0)) throw UsageError("--yaw-rate", "expected > 0 (rad/s)");
  if (threads < 1 || threads > 64) throw UsageError("--threads", "expected 1 to 64");
  if (published.snapshot_every < 1) throw UsageError("--snapshot-every", "expected >= 1");
  if (map_fusion != MapFusion::kLoop && !publish_map) {
    throw UsageError("--map-fusion", "needs --publish-map true");
  }
  integrator.threads = threads;
  map::ApplyCompat(compat, integrator);
  if (compat == map::Compat::kSeedCode) {  // the authors' utilities and planner too
    utility_params.seed_code = true;
    view.plane_margin = 0.70711 * integrator.resolution;
    planner.collision_overshoot = 0.5;
    interest_rb_swap = true;
    spin_levels = 4;
  }
  view.Check();
  planner.Check();
  utility_params.Check();
  integrator.Check();
}

namespace {

// Position of take-off level j (0 = the lowest).
Eigen::Vector3d LevelPosition(const ExploreOptions& o, const View& start, int j) {
  if (o.spin_levels == 1) return start.position_W;
  Eigen::Vector3d p = start.position_W + o.spin_shift * Eigen::Vector3d(j, -j, 0);
  p.z() = o.spin_low + j * (start.position_W.z() - o.spin_low) / (o.spin_levels - 1);
  return p;
}

}  // namespace

std::vector<View> TakeOffViews(const ExploreOptions& options, const View& start) {
  std::vector<View> views;
  for (int j = 0; j < options.spin_levels; ++j) {
    const Eigen::Vector3d p = LevelPosition(options, start, j);
    for (int k = 0; k < options.spin_steps; ++k) {
      views.push_back({p, start.yaw + 2 * std::numbers::pi * k / options.spin_steps});
    }
  }
  return views;
}

View PlanningStart(const ExploreOptions& options, const View& start) {
  return {LevelPosition(options, start, options.spin_levels - 1), start.yaw};
}

void ResolveInterest(ExploreOptions& options, const LabelSet& labels) {
  options.utility_params.interest_labels =
      MakeUtilityParams(options.utility, options.interest, labels).interest_labels;
  options.utility_params.matchable_labels.clear();
  if (!options.interest_rb_swap) return;
  for (const char* name : {"sofa", "vase"}) {  // the notes on the authors' code
    if (const std::optional<int> id = labels.Find(name)) {
      options.utility_params.matchable_labels.push_back(static_cast<uint8_t>(*id + 1));
    }
  }
  if (options.utility_params.matchable_labels.empty()) {
    // No class can match: a label no voxel carries keeps the set non-empty (empty = all).
    options.utility_params.matchable_labels.push_back(255);
  }
}

namespace {

// The world, the utility and the run's name, iterations, seed and gain evaluator.
void AddRunOptions(CLI::App& cli, ExploreOptions& o) {
  cli.add_option("--world", o.world, "World JSON (data/worlds/*.json)")->required();
  cli.add_option("--utility", o.utility,
                 "volumetric | pure_entropy | average_entropy | occlusion_aware | "
                 "unobserved_voxels | svv | svoi | svoi_person");
  cli.add_option("--name", o.name,
                 "Configuration name in reports (runs of one name are seeds of one row; "
                 "default: the utility)");
  cli.add_option("--interest", o.interest, "SVOI interest classes by name (default: all)")
      ->delimiter(',');
  cli.add_option("--iterations", o.iterations, "Planning iterations after the take-off turn");
  cli.add_option("--seed", o.seed, "The run's seed (planner sampling)");
  app::AddChoice(cli, "--evaluator", o.evaluator, kEvaluatorNames,
                 "Gain evaluator: raycast | exhaustive");
}

// The planner's view, the utilities' parameters and the RRT.
void AddPlannerOptions(CLI::App& cli, ExploreOptions& o) {
  cli.add_option("--hfov-view", o.view.hfov_deg, "Planner view: horizontal FOV (degrees)");
  cli.add_option("--vfov-view", o.view.vfov_deg, "Planner view: vertical FOV (degrees)");
  cli.add_option("--gain-range", o.view.range, "Planner view: gain range (m)");
  cli.add_option("--alpha", o.utility_params.alpha, "SVV/SVOI weight of unknown voxels");
  cli.add_option("--beta", o.utility_params.beta, "SVV/SVOI weight of semantic voxels");
  cli.add_option("--confidence-threshold", o.utility_params.confidence_threshold,
                 "SVV low-confidence threshold; also the 'all labelled' termination");
  cli.add_option("--visits-threshold", o.utility_params.visits_threshold,
                 "SVOI counts interest voxels visited fewer times");
  cli.add_option("--lambda", o.utility_params.lambda, "Branch gain discount exp(-lambda d)");
  cli.add_option("--min-nodes", o.planner.min_nodes, "RRT: grow at least this many nodes (N_max)");
  cli.add_option("--max-nodes", o.planner.max_nodes, "RRT: give up after this many (N_TOL)");
  cli.add_option("--extension-range", o.planner.extension_range, "RRT: longest edge (m)");
  cli.add_option("--collision-box", o.planner.collision_box, "RRT: box swept along edges (m)");
  cli.add_option("--max-samples", o.planner.max_samples, "RRT: sampling attempts per plan");
  cli.add_option("--collision-overshoot", o.planner.collision_overshoot,
                 "RRT: the collision sweep goes on this far past an edge's end (m)");
  cli.add_option("--plane-margin", o.view.plane_margin,
                 "Planner view: a voxel centre must lie this far inside each side plane (m)");
}

// The loop's map: fusion, resolution, ranges and the authors' quirks.
void AddLoopMapOptions(CLI::App& cli, ExploreOptions& o) {
  cli.add_option("--visits-reset", o.integrator.visits_reset,
                 "The loop's map: visits go back to 0 when a voxel sees its class again");
  cli.add_option("--interest-rb-swap", o.interest_rb_swap,
                 "SVOI recognises only sofa and vase (the authors' swapped red and blue)");
  app::AddChoice(cli, "--fusion", o.integrator.fusion, kFusionNames,
                 "The loop's semantic fusion: max | bayes");
  cli.add_option("--resolution", o.integrator.resolution, "Map voxel edge (m)");
  cli.add_option("--max-range", o.integrator.max_range, "Sensor range for mapping (m)");
  cli.add_option("--carve-range", o.integrator.carve_range, "Free space carved up to (m)");
  app::AddChoice(cli, "--compat", o.compat, kCompatNames,
                 "none | seed-code (the authors' utilities and map)");
}

// The take-off turn, the sensor, the synthetic segmentation, sensing in flight, threads.
void AddSensingOptions(CLI::App& cli, ExploreOptions& o) {
  cli.add_option("--spin-steps", o.spin_steps, "Take-off: views turning on the spot");
  cli.add_option("--spin-levels", o.spin_levels,
                 "Take-off: turns at this many heights, from --spin-low up to the start's");
  cli.add_option("--spin-low", o.spin_low, "Take-off: height of the lowest turn (m)");
  cli.add_option("--spin-shift", o.spin_shift, "Take-off: each level shifted by (+s, -s, 0) (m)");
  cli.add_option("--width", o.width, "Image width in pixels");
  cli.add_option("--height", o.height, "Image height in pixels");
  cli.add_option("--hfov", o.hfov_deg, "Camera horizontal FOV (degrees)");
  cli.add_option("--clip-near", o.clip_near, "Nearest surface the sensor sees (m)");
  cli.add_option("--clip-far", o.clip_far, "Farthest surface the sensor sees (m)");
  cli.add_option("--segment-seed", o.segment_seed,
                 "Synthetic segmentation seed (= semexp-segment --seed)");
  cli.add_option("--noise-model", o.noise_model,
                 "Synthetic segmentation noise model (default data/segmentation/synthetic.yaml)");
  cli.add_option("--frame-period", o.frame_period,
                 "Seconds between frames (take-off turn; every frame without --sense-in-flight)");
  cli.add_option("--sense-in-flight", o.sense_in_flight,
                 "Sense along each flown edge at --sense-rate, not only at the reached node");
  cli.add_option("--sense-rate", o.sense_rate, "Frames per second of flight when sensing in flight");
  cli.add_option("--flight-speed", o.flight_speed, "Speed along an edge (m/s)");
  cli.add_option("--yaw-rate", o.yaw_rate, "Turn rate along an edge (rad/s)");
  cli.add_option("--threads", o.threads,
                 "Threads for fusion and gain evaluation (results identical for any count)");
}

// --publish-map and what the published map records.
void AddPublishOptions(CLI::App& cli, ExploreOptions& o) {
  cli.add_option("--publish-map", o.publish_map,
                 "Publish the loop's map as RUN/map, as segment, annotate and fuse with the "
                 "loop's options would (true|false)");
  cli.add_option("--snapshot-every", o.published.snapshot_every,
                 "With --publish-map: snapshot every N iterations (and after the last)");
  cli.add_option("--history", o.published.history,
                 "With --publish-map: record voxel updates in run.db (true|false)");
  app::AddChoice(cli, "--map-fusion", o.map_fusion,
                 {{"loop", MapFusion::kLoop}, {"max", MapFusion::kMax}, {"bayes", MapFusion::kBayes}},
                 "With --publish-map: the published map's fusion, loop | max | bayes (another "
                 "than the loop's fuses the same frames into a second map; the flight is the "
                 "loop's)");
}

}  // namespace

void AddExploreOptions(CLI::App& cli, ExploreOptions& o) {
  // In --help's order.
  AddRunOptions(cli, o);
  AddPlannerOptions(cli, o);
  AddLoopMapOptions(cli, o);
  AddSensingOptions(cli, o);
  AddPublishOptions(cli, o);
}

map::IntegratorOptions ExploreOptions::PublishedIntegrator() const {
  map::IntegratorOptions options = integrator;
  if (map_fusion == MapFusion::kMax) options.fusion = map::Fusion::kMax;
  if (map_fusion == MapFusion::kBayes) options.fusion = map::Fusion::kBayes;
  return options;
}

ExploreOptions RecordedExploreOptions(db::Database& database,
                                      const std::filesystem::path& run_dir) {
  const io::RunLayout run(run_dir);
  const std::optional<app::RecordedOptions> recorded =
      app::RecordedOptionsJson(database, "explore");
  Require(recorded.has_value(), run.db().string(), "stage_runs",
          "no successful semexp-explore run recorded (run semexp-explore first)");
  ExploreOptions options;
  CLI::App cli;
  AddExploreOptions(cli, options);
  app::ParseRecordedOptions(*recorded, cli, run.db(), "explore", {{"world", run.world().string()}});
  try {
    options.Check();
  } catch (const UsageError& e) {
    throw Error(run.db().string(), app::OptionsField(*recorded),
                "recorded " + e.field() + ": " + e.message());
  }
  return options;
}

}  // namespace semexp::stages
