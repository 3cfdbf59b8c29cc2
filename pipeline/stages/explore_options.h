#pragma once

// semexp-explore's options: the struct, its command line (which is also the recorded options
// JSON's format) and the options an explored run recorded, for the stages that re-read them.

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/core/labels.h"
#include "pipeline/map/integrator.h"
#include "pipeline/planner/rrt.h"
#include "pipeline/planner/utility.h"
#include "pipeline/planner/view.h"
#include "pipeline/planner/visibility.h"
#include "pipeline/stages/fused_map.h"

namespace semexp::db {
class Database;
}
namespace CLI {
class App;
}

namespace semexp::stages {

// --evaluator's names.
inline const std::vector<std::pair<std::string, planner::Evaluator>> kEvaluatorNames = {
    {"raycast", planner::Evaluator::kRaycast}, {"exhaustive", planner::Evaluator::kExhaustive}};

// The fusion of the map semexp-explore --publish-map publishes.
enum class MapFusion { kLoop, kMax, kBayes };

// Options of semexp-explore (defaults = the paper's experiment; schemas/options.md).
struct ExploreOptions {
  std::string world;                   // world JSON
  std::string utility = "volumetric";  // one of the seven, or svoi_person
  std::string name;  // the run's configuration name in reports; empty = the utility's name
  std::vector<std::string> interest;   // SVOI interest classes by name (empty = all)
  int iterations = 120;                // planning iterations after the take-off turn
  uint64_t seed = 1;                   // the run's one seed: planner samples (per iteration)
  planner::Evaluator evaluator = planner::Evaluator::kRaycast;  // --evaluator raycast | exhaustive
  planner::ViewModel view;                      // frustum and gain range
  planner::UtilityParams utility_params;        // α, β, thresholds, λ (interest set from `interest`)
  planner::PlannerOptions planner;              // RRT sizes, edge length, collision box
  map::IntegratorOptions integrator;  // the loop's map and fusion (= semexp-fuse defaults)
  map::Compat compat = map::Compat::kNone;  // seed-code: the authors' utilities and map
  int spin_steps = 12;                 // take-off: views turning on the spot (iteration 0)
  // The take-off turn at `spin_levels` heights (the authors' code: 4), from `spin_low` up to the
  // start's height in equal steps, level j shifted by (j, -j, 0) x `spin_shift`; planning starts
  // at the last level's position with the start's yaw.
  int spin_levels = 1;
  double spin_low = 0.05;   // m
  double spin_shift = 0.2;  // m per level
  // The sensor (= semexp-simulate defaults) and the segmentation (= semexp-segment defaults).
  int width = 640;
  int height = 480;
  double hfov_deg = 60;
  double clip_near = 0.3;
  double clip_far = 8.0;
  uint64_t segment_seed = 1;  // semexp-segment --seed that reproduces the loop
  std::string noise_model;    // empty = data/segmentation/synthetic.yaml
  double frame_period = 0.2;  // seconds between frames (5 Hz) when not sensing in flight
  // Sensing in flight: frames along each flown edge, at `sense_rate` per second of flight; the
  // edge takes max(length / flight_speed, |yaw change| / yaw_rate) (nbvplanner's v_max, dyaw_max).
  bool sense_in_flight = false;
  double sense_rate = 5;       // Hz (the authors' camera)
  double flight_speed = 0.25;  // m/s
  double yaw_rate = 0.5;       // rad/s
  int threads = 2;            // fusion and gain threads; flight, map and log identical for any
  bool interest_rb_swap = false;  // the authors' bug: SVOI recognises only sofa and vase
  // Publish the loop's map as RUN/map (log, snapshots, voxel history, maps): byte for byte what
  // segment, annotate and fuse with the loop's options would make, without that second pass.
  bool publish_map = false;
  FusedMapOptions published;  // with publish_map: snapshots and voxel history (= semexp-fuse's)
  // With publish_map: the published map's semantic fusion. kLoop publishes the loop's map; max or
  // bayes other than the loop's fuses the same frames a second time, into a map of its own, so
  // one flight (planned on the loop's map) yields a map of the other fusion.
  MapFusion map_fusion = MapFusion::kLoop;

  // The published map's integrator options: the loop's, with map_fusion's fusion.
  map::IntegratorOptions PublishedIntegrator() const;
  // True when the published map is not the loop's (map_fusion names the other fusion).
  bool PublishesOtherFusion() const { return PublishedIntegrator().fusion != integrator.fusion; }

  void Check();  // applies compat and threads to the sub-options; throws UsageError
};

// The take-off turn's views from `start` (the world's start pose), in flight order, and the view
// planning starts from after it.
std::vector<planner::View> TakeOffViews(const ExploreOptions& options, const planner::View& start);
planner::View PlanningStart(const ExploreOptions& options, const planner::View& start);

// Sets the utility parameters' label sets from the class names (SVOI's interest classes; the
// classes --interest-rb-swap leaves recognisable) against the world's label set. Throws
// UsageError naming the option for an unknown class.
void ResolveInterest(ExploreOptions& options, const LabelSet& labels);

// Adds every explore option to `cli`: the one mapping between ExploreOptions and the command line,
// the --config YAML and the options JSON a run records.
void AddExploreOptions(CLI::App& cli, ExploreOptions& options);

// The options of the run's last successful semexp-explore, parsed strictly (every option recorded,
// nothing unknown) and checked; the world is the run's copy, RUN/world.json. Throws Error naming
// run.db (and the stage run) when there is none or the record does not match the options.
ExploreOptions RecordedExploreOptions(db::Database& database, const std::filesystem::path& run_dir);

}  // namespace semexp::stages
