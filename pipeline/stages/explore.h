#pragma once

#include <string>
#include <vector>

#include "pipeline/map/integrator.h"
#include "pipeline/planner/rrt.h"
#include "pipeline/planner/utility.h"
#include "pipeline/planner/view.h"
#include "pipeline/planner/visibility.h"

namespace CLI {
class App;
}
namespace semexp::app {
struct StageContext;
}

namespace semexp::stages {

// Options of semexp-explore (defaults = the paper's experiment; schemas/options.md).
struct ExploreOptions {
  std::string world;                   // world JSON
  std::string utility = "volumetric";  // one of the seven, or svoi_person
  std::string name;  // the run's configuration name in reports; empty = the utility's name
  std::vector<std::string> interest;   // SVOI interest classes by name (empty = all)
  int iterations = 120;                // planning iterations after the take-off turn
  uint64_t seed = 1;                   // the run's one seed: planner samples (per iteration)
  std::string evaluator = "raycast";   // gain evaluator: raycast | exhaustive
  planner::ViewModel view;                      // frustum and gain range
  planner::UtilityParams utility_params;        // α, β, thresholds, λ (interest set from `interest`)
  planner::PlannerOptions planner;              // RRT sizes, edge length, collision box
  map::IntegratorOptions integrator;   // the loop's fusion (= semexp-fuse defaults)
  std::string fusion = "max";          // max | bayes
  std::string compat = "none";         // none | seed-code (authors' utilities and map)
  int spin_steps = 12;                 // take-off: views turning on the spot (iteration 0)
  // The sensor (= semexp-simulate defaults) and the segmentation (= semexp-segment defaults).
  int width = 640;
  int height = 480;
  double hfov_deg = 60;
  double clip_near = 0.3;
  double clip_far = 8.0;
  uint64_t segment_seed = 1;  // semexp-segment --seed that reproduces the loop
  std::string noise_model;    // empty = data/segmentation/synthetic.yaml
  double frame_period = 0.2;  // seconds between frames (5 Hz)
  int threads = 2;            // fusion and gain threads; flight, map and log identical for any

  void Check();  // resolves fusion/compat into the sub-options; throws UsageError
};

// Adds every explore option to `cli` (shared by semexp-explore and semexp-replay, which re-reads
// the options a run recorded).
void AddExploreOptions(CLI::App& cli, ExploreOptions& options);

// The closed loop: take-off turn, then plan → move → render → segment → annotate → fuse per
// iteration. Writes RUN/flight, RUN/map/explore_final.ot and run.db iterations/candidates.
void RunExplore(ExploreOptions options, app::StageContext& ctx);

}  // namespace semexp::stages
