#include "pipeline/stages/explore.h"

#include <unistd.h>

#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <numbers>
#include <optional>
#include <system_error>
#include <vector>

#include "pipeline/app/records.h"
#include "pipeline/app/stage.h"
#include "pipeline/cloud/cloud.h"
#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"
#include "pipeline/core/progress.h"
#include "pipeline/core/random.h"
#include "pipeline/db/database.h"
#include "pipeline/db/planner_log.h"
#include "pipeline/io/flight.h"
#include "pipeline/io/pcd.h"
#include "pipeline/io/trajectory.h"
#include "pipeline/io/map_io.h"
#include "pipeline/planner/gains.h"
#include "pipeline/planner/visibility.h"
#include "pipeline/render/renderer.h"
#include "pipeline/segmentation/noise_model.h"
#include "pipeline/segmentation/synthetic.h"
#include "pipeline/sensor/sensor_frame.h"
#include "pipeline/world/world.h"

namespace semexp::stages {

using namespace semexp::planner;  // the algorithms this stage runs

namespace {

// Every occupied voxel labelled with at least `threshold` confidence (the planner's termination, schemas/utilities.md).
bool AllLabelled(const map::SemanticOcTree& tree, double threshold) {
  size_t occupied = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    ++occupied;
    if (it->label == 0 || it->confidence < threshold) return false;
  }
  return occupied > 0;
}

// One planning iteration as the planner log records it.
struct PlanRecord {
  int iteration = 0;
  Plan plan;
  View flown;
  double plan_seconds = 0;
  double path_length = 0;
};

// One planning iteration as a planner-log entry of run.db.
db::PlannedIteration LogEntry(const PlanRecord& r, const std::string& utility) {
  const Plan& plan = r.plan;
  db::PlannedIteration entry;
  db::IterationRow& it = entry.iteration;
  it.iteration = r.iteration;
  it.flown = {r.flown.position_W.x(), r.flown.position_W.y(), r.flown.position_W.z(), r.flown.yaw};
  it.gain = plan.nodes[static_cast<size_t>(plan.best)].branch_gain;
  it.tree_size = static_cast<int>(plan.nodes.size());
  it.plan_seconds = r.plan_seconds;
  it.path_length = r.path_length;
  it.utility = utility;
  for (size_t i = 0; i < plan.nodes.size(); ++i) {
    const TreeNode& n = plan.nodes[i];
    db::CandidateRow c;
    c.node = static_cast<int>(i);
    if (n.parent >= 0) c.parent = n.parent;
    c.view = {n.view.position_W.x(), n.view.position_W.y(), n.view.position_W.z(), n.view.yaw};
    c.gain = n.gain;
    c.branch_gain = n.branch_gain;
    c.chosen = static_cast<int>(i) == plan.best;
    entry.candidates.push_back(c);
  }
  return entry;
}

}  // namespace

void RunExplore(ExploreOptions options, app::StageContext& ctx) {
  const world::World world = world::LoadWorld(options.world);
  const LabelSet labels = LabelSet::LoadNamed(world.label_set);
  {
    // Utility and interest classes against the world's label set: before any work.
    const UtilityParams named = MakeUtilityParams(options.utility, options.interest, labels);
    options.utility_params.interest_labels = named.interest_labels;
  }
  const Utility utility = UtilityFromName(options.utility);
  options.integrator.num_classes = static_cast<int>(labels.size());
  options.integrator.Check();
  ctx.run->AddArtifact(db::Role::kIn, options.world);
  // The run keeps its world (replay and metrics need nothing outside the run directory); it is
  // written only with the flight, so a failed explore leaves the previous one.
  const std::string world_text = ReadFile(options.world);

  const std::string noise_path =
      options.noise_model.empty() ? segmentation::DefaultNoiseModelPath() : options.noise_model;
  const segmentation::NoiseModel noise = segmentation::LoadNoiseModel(noise_path, labels);
  ctx.run->AddArtifact(db::Role::kIn, noise_path);

  PinholeCamera camera = PinholeCamera::FromHorizontalFov(
      options.width, options.height, options.hfov_deg * std::numbers::pi / 180.0);
  camera.max_range = options.integrator.max_range;
  render::Renderer renderer(camera.width, camera.height);
  renderer.SetScene(world::Triangulate(world));

  map::SemanticOcTree tree(options.integrator.resolution);
  map::Integrator integrator(tree, options.integrator);
  const cloud::AnnotateOptions annotate;  // semexp-annotate's defaults
  // The planner's copy of the map, built once and updated with each frame's changes.
  Visibility visibility(tree, world.bounds, options.view, EvaluatorFromName(options.evaluator),
                        {}, options.threads);
  std::vector<map::NodeChange> changes;

  StagingDir staging(ctx.run_dir / "flight");
  io::Flight header;
  header.camera = camera;
  header.label_set = world.label_set;
  header.world = world.name;
  header.has_iterations = true;
  io::FlightWriter writer(staging.path(), header);
  size_t frame_index = 0;

  // Render, record and map one view exactly as the offline chain will see it again.
  auto capture = [&](const View& view, int iteration) {
    const Transform T_W_C = io::RoundTripTum(CameraFromYaw(view.position_W, view.yaw));
    io::FlightFrame frame;
    frame.time = static_cast<double>(frame_index) * options.frame_period;
    frame.timestamp = io::FormatTimestamp(frame.time);
    frame.T_W_C = T_W_C;
    frame.iteration = iteration;
    ++frame_index;
    const sensor::SensorFrame sensed = sensor::EncodeView(
        renderer.Render(camera, T_W_C, options.clip_near, options.clip_far), camera);
    const segmentation::FrameSegmentation seg = segmentation::SegmentSynthetic(
        noise, camera, sensed.labels, sensed.depth,
        segmentation::FrameSeed(options.segment_seed, frame.timestamp));
    changes.clear();
    integrator.Integrate(cloud::Backproject(camera, T_W_C, sensed.depth, &seg, annotate), nullptr,
                         &changes);
    visibility.Update(changes);
    writer.AddFrame(frame, sensed.rgb, sensed.depth, &sensed.labels, &sensed.instances);
  };

  const int64_t run_id = ctx.run->id();
  std::vector<PlanRecord> log;
  View current{world.start_position, world.start_yaw};
  for (int k = 0; k < options.spin_steps; ++k) {
    capture({current.position_W, current.yaw + 2 * std::numbers::pi * k / options.spin_steps}, 0);
  }

  const Rrt rrt(tree, world.bounds, options.planner);
  std::vector<View> reseed;
  std::string reason = "iterations";
  int last_recorded = 0;
  Progress progress("explore", static_cast<size_t>(options.iterations), ctx.progress);
  for (int it = 1; it <= options.iterations; ++it) {
    std::mt19937_64 rng(StreamSeed(options.seed, static_cast<uint64_t>(it)));
    const auto start = std::chrono::steady_clock::now();
    const Plan plan =
        rrt.Grow(current, reseed,
                 UtilityGains(visibility, utility, options.utility_params, tree.getResolution()),
                 options.utility_params, rng);
    const double plan_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!plan.found || plan.branch.size() < 2) {
      reason = "no_gain";
      break;
    }
    const View target = plan.nodes[static_cast<size_t>(plan.branch[1])].view;
    reseed.clear();
    for (size_t b = 2; b < plan.branch.size(); ++b) {
      reseed.push_back(plan.nodes[static_cast<size_t>(plan.branch[b])].view);
    }
    log.push_back(
        {it, plan, target, plan_seconds, (target.position_W - current.position_W).norm()});
    last_recorded = it;
    current = target;
    capture(current, it);
    progress.Tick();
    if (AllLabelled(tree, options.utility_params.confidence_threshold)) {
      reason = "labelled";
      break;
    }
  }
  progress.Done();

  // Everything is written under temporary names first; the database (planner log, frames) and
  // then the files are replaced only once the whole run has succeeded.
  writer.Finish();
  const fs::path map_dir = ctx.run_dir / "map";
  EnsureWritableDir(map_dir);
  const fs::path final_map = map_dir / "explore_final.ot";
  const fs::path tmp = map_dir / (".explore_final.ot.tmp-" + std::to_string(::getpid()));
  struct RemoveUnlessPublished {
    const fs::path& path;
    ~RemoveUnlessPublished() {
      std::error_code ignored;
      fs::remove(path, ignored);  // a no-op once renamed
    }
  } tmp_guard{tmp};
  io::WriteSemanticTree(tree, tmp);
  {
    // The planner log is replaced only when the whole run succeeds, so a failed or killed
    // explore leaves the previous log as it was.
    db::Transaction tx(*ctx.db);
    std::vector<db::PlannedIteration> entries;
    for (const PlanRecord& r : log) entries.push_back(LogEntry(r, options.utility));
    db::ReplacePlannerLog(*ctx.db, run_id, entries);
    if (last_recorded > 0) db::SetTerminationReason(*ctx.db, last_recorded, reason);
    app::RecordFrames(*ctx.db, run_id, io::ReadFlight(staging.path()));
    tx.Commit();
  }
  staging.Commit();
  std::error_code ec;
  fs::rename(tmp, final_map, ec);
  if (ec) throw Error(final_map.string(), "", "cannot publish: " + ec.message());
  WriteFileAtomic(ctx.run_dir / "world.json", world_text);

  ctx.run->AddOutputsUnder(ctx.run_dir / "flight");
  ctx.run->AddArtifact(db::Role::kOut, final_map);
  ctx.run->AddArtifact(db::Role::kOut, ctx.run_dir / "world.json");
  ctx.Log(std::to_string(last_recorded) + " iterations (" + reason + "), " +
          std::to_string(frame_index) + " frames, map " + final_map.string());
}

}  // namespace semexp::stages
