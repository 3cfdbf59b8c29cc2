#include "pipeline/import/tum.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <tuple>

#include "pipeline/app/stage.h"
#include "pipeline/core/error.h"
#include "pipeline/import/camera_file.h"
#include "pipeline/import/import_common.h"
#include "pipeline/import/poses.h"
#include "pipeline/io/trajectory.h"

namespace semexp::import {

PinholeCamera TumPreset(const std::string& name) {
  // vision.in.tum.de/data/datasets/rgbd-dataset/file_formats, "Intrinsic Camera Calibration".
  PinholeCamera c;
  c.width = 640;
  c.height = 480;
  if (name == "fr1") {
    std::tie(c.fx, c.fy, c.cx, c.cy) = std::make_tuple(517.3, 516.5, 318.6, 255.3);
  } else if (name == "fr2") {
    std::tie(c.fx, c.fy, c.cx, c.cy) = std::make_tuple(520.9, 521.0, 325.1, 249.7);
  } else if (name == "fr3") {
    std::tie(c.fx, c.fy, c.cx, c.cy) = std::make_tuple(535.4, 539.2, 320.1, 247.6);
  } else {
    throw UsageError("--preset", "expected fr1, fr2 or fr3, got '" + name + "'");
  }
  return c;
}

PinholeCamera TumOptions::Camera() const {
  PinholeCamera c = preset.empty() ? ReadCameraFile(camera) : TumPreset(preset);
  c.depth_scale = depth_scale;
  c.min_range = min_range;
  c.max_range = max_range;
  return c;
}

void TumOptions::Check() const {
  if (src.empty()) throw UsageError("SRC", "is required");
  if (camera.empty() == preset.empty()) {
    throw UsageError("--camera", "give exactly one of --camera FILE and --preset fr1|fr2|fr3");
  }
  if (!preset.empty()) TumPreset(preset);
  if (!(max_dt > 0)) throw UsageError("--max-dt", "expected > 0");
  if (!(max_pose_gap > 0)) throw UsageError("--max-pose-gap", "expected > 0");
  if (!(depth_scale > 0)) throw UsageError("--depth-scale", "expected > 0");
  if (!(min_range >= 0 && max_range > min_range)) {
    throw UsageError("--max-range", "expected 0 <= min-range < max-range");
  }
}

std::vector<TumEntry> ReadTumListing(const fs::path& path) {
  std::ifstream in(path);
  Require(in.good(), path.string(), "", "file not found");
  std::vector<TumEntry> entries;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream words(line);
    TumEntry e;
    std::string extra;
    const std::string where = "line " + std::to_string(number);
    Require(static_cast<bool>(words >> e.stamp_text >> e.file) && !(words >> extra), path.string(),
            where, "expected 'timestamp filename'");
    char* end = nullptr;
    e.stamp = std::strtod(e.stamp_text.c_str(), &end);
    Require(*end == '\0' && std::isfinite(e.stamp), path.string(), where,
            "timestamp '" + e.stamp_text + "' is not a finite number");
    entries.push_back(std::move(e));
  }
  return entries;
}

std::vector<std::pair<size_t, size_t>> Associate(const std::vector<double>& rgb,
                                                 const std::vector<double>& depth, double max_dt) {
  struct Candidate {
    double diff;
    size_t a, b;
  };
  std::vector<Candidate> candidates;
  for (size_t a = 0; a < rgb.size(); ++a) {
    for (size_t b = 0; b < depth.size(); ++b) {
      const double diff = std::abs(rgb[a] - depth[b]);
      if (diff < max_dt) candidates.push_back({diff, a, b});
    }
  }
  // associate.py sorts (diff, a, b) tuples: ties go to the smaller stamps.
  std::sort(candidates.begin(), candidates.end(), [&](const Candidate& x, const Candidate& y) {
    return std::tie(x.diff, rgb[x.a], depth[x.b], x.a, x.b) <
           std::tie(y.diff, rgb[y.a], depth[y.b], y.a, y.b);
  });
  std::vector<bool> rgb_used(rgb.size()), depth_used(depth.size());
  std::vector<std::pair<size_t, size_t>> pairs;
  for (const Candidate& c : candidates) {
    if (rgb_used[c.a] || depth_used[c.b]) continue;
    rgb_used[c.a] = depth_used[c.b] = true;
    pairs.emplace_back(c.a, c.b);
  }
  std::sort(pairs.begin(), pairs.end(), [&](const auto& x, const auto& y) {
    return std::tie(rgb[x.first], x.first) < std::tie(rgb[y.first], y.first);
  });
  return pairs;
}

void ImportTum(const TumOptions& options, app::StageContext& ctx) {
  const fs::path src = options.src;
  Require(fs::is_directory(src), src.string(), "", "not a directory");
  const PinholeCamera camera = options.Camera();
  const auto rgb = ReadTumListing(src / "rgb.txt");
  const auto depth = ReadTumListing(src / "depth.txt");
  const auto truth = io::ReadTumTrajectory(src / "groundtruth.txt");
  for (const char* name : {"rgb.txt", "depth.txt", "groundtruth.txt"}) {
    ctx.run->AddArtifact(db::Role::kIn, src / name);
  }
  if (!options.camera.empty()) ctx.run->AddArtifact(db::Role::kIn, options.camera);

  std::vector<StampedPose> poses;
  for (const auto& p : truth) poses.push_back({p.time, p.T_W_C});
  std::vector<double> rgb_t, depth_t;
  for (const auto& e : rgb) rgb_t.push_back(e.stamp);
  for (const auto& e : depth) depth_t.push_back(e.stamp);
  const auto pairs = Associate(rgb_t, depth_t, options.max_dt);

  // Poses first, so the log says what was dropped before any image is read.
  struct Pick {
    io::FlightFrame frame;
    size_t rgb, depth;
  };
  std::vector<Pick> picks;
  size_t no_pose = 0;
  for (const auto& [a, b] : pairs) {
    // The depth image is what gets back-projected, so its stamp decides the pose.
    const auto T_W_C = InterpolatePose(poses, depth[b].stamp, options.max_pose_gap);
    if (!T_W_C) {
      ++no_pose;
      continue;
    }
    Pick p{{}, a, b};
    p.frame.timestamp = io::FormatTimestamp(rgb[a].stamp);
    p.frame.time = rgb[a].stamp;
    p.frame.T_W_C = *T_W_C;
    p.frame.iteration = static_cast<int>(picks.size());
    Require(picks.empty() || p.frame.timestamp != picks.back().frame.timestamp,
            (src / "rgb.txt").string(), rgb[a].stamp_text,
            "two frames share the timestamp " + p.frame.timestamp + " (6 decimals)");
    picks.push_back(std::move(p));
  }
  ctx.Log("associated " + std::to_string(pairs.size()) + " of " + std::to_string(rgb.size()) +
          " rgb / " + std::to_string(depth.size()) + " depth images; dropped " +
          std::to_string(no_pose) + " with no ground-truth pose at the depth stamp");
  Require(!picks.empty(), (src / "groundtruth.txt").string(), "",
          "no associated frame lies within the ground truth (check --max-dt, --max-pose-gap)");

  FlightImport flight(ctx, camera);
  for (const Pick& p : picks)
    flight.AddFrame(p.frame, src / rgb[p.rgb].file, src / depth[p.depth].file);
  flight.Commit();
}

}  // namespace semexp::import
