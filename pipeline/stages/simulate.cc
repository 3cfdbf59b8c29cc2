#include "pipeline/stages/simulate.h"

#include <cmath>
#include <numbers>

#include "pipeline/app/record_frames.h"
#include "pipeline/app/stage.h"
#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"
#include "pipeline/core/progress.h"
#include "pipeline/db/database.h"
#include "pipeline/io/flight.h"
#include "pipeline/io/run_layout.h"
#include "pipeline/io/trajectory.h"
#include "pipeline/render/renderer.h"
#include "pipeline/sensor/sensor_frame.h"
#include "pipeline/world/world.h"

namespace semexp::stages {

using sensor::EncodeView;
using sensor::SensorFrame;

PinholeCamera SimulateOptions::Camera() const {
  PinholeCamera camera =
      PinholeCamera::FromHorizontalFov(width, height, hfov_deg * std::numbers::pi / 180.0);
  camera.depth_scale = depth_scale;
  camera.min_range = min_range;
  camera.max_range = max_range;
  return camera;
}

void SimulateOptions::Check() const {
  if (world.empty()) throw UsageError("--world", "is required");
  if (trajectory.empty()) throw UsageError("--trajectory", "is required");
  if (width <= 0 || width > 8192) throw UsageError("--width", "expected 1..8192");
  if (height <= 0 || height > 8192) throw UsageError("--height", "expected 1..8192");
  if (!(hfov_deg > 0 && hfov_deg < 180)) throw UsageError("--hfov", "expected 0 < hfov < 180");
  if (!(depth_scale > 0)) throw UsageError("--depth-scale", "expected > 0");
  if (!(min_range >= 0 && max_range > min_range)) {
    throw UsageError("--max-range", "expected 0 <= min-range < max-range");
  }
  if (!(clip_near > 0 && clip_far > clip_near)) {
    throw UsageError("--clip-far", "expected 0 < clip-near < clip-far");
  }
  if (clip_far * depth_scale > 65535) {
    throw UsageError("--clip-far", "clip-far × depth-scale must fit a 16-bit depth PNG (≤ 65535)");
  }
  if (segments < 3 || segments > 1024) throw UsageError("--segments", "expected 3..1024");
}

void RunSimulate(const SimulateOptions& options, app::StageContext& ctx) {
  const world::World world = world::LoadWorld(options.world);
  const auto poses = io::ReadTumTrajectory(options.trajectory);
  ctx.run->AddArtifact(db::Role::kIn, options.world);
  ctx.run->AddArtifact(db::Role::kIn, options.trajectory);

  const PinholeCamera camera = options.Camera();
  render::Renderer renderer(camera.width, camera.height);
  renderer.SetScene(world::Triangulate(world, options.segments));

  StagingDir staging(io::RunLayout(ctx.run_dir).flight());
  io::Flight header;
  header.camera = camera;
  header.label_set = world.label_set;
  header.world = world.name;
  io::FlightWriter writer(staging.path(), header);
  std::vector<io::FlightFrame> frames;
  Progress progress("simulate", poses.size(), ctx.progress);
  for (size_t i = 0; i < poses.size(); ++i) {
    const render::RenderedView view =
        renderer.Render(camera, poses[i].T_W_C, options.clip_near, options.clip_far);
    const SensorFrame sensed = EncodeView(view, camera);
    io::FlightFrame frame;
    frame.timestamp = poses[i].timestamp;
    frame.time = poses[i].time;
    frame.T_W_C = poses[i].T_W_C;
    frame.iteration = static_cast<int>(i);
    writer.AddFrame(frame, sensed.rgb, sensed.depth, &sensed.labels, &sensed.instances);
    frames.push_back(frame);
    progress.Tick();
  }
  writer.Finish();
  progress.Done();
  staging.Commit();

  const fs::path flight_dir = io::RunLayout(ctx.run_dir).flight();
  app::RecordFrames(*ctx.db, ctx.run->id(), io::ReadFlight(flight_dir));
  ctx.run->AddOutputsUnder(flight_dir);
  ctx.Log("wrote " + std::to_string(frames.size()) + " frames to " + flight_dir.string());
}

}  // namespace semexp::stages
