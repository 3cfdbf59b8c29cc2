#include "pipeline/import/threedmatch.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <regex>
#include <sstream>
#include <vector>

#include "pipeline/app/stage.h"
#include "pipeline/core/error.h"
#include "pipeline/import/import_common.h"
#include "pipeline/io/image_io.h"
#include "pipeline/io/trajectory.h"

namespace semexp::import {
namespace {

// Rows of whitespace-separated numbers (blank lines skipped); errors name file and line.
std::vector<std::vector<double>> ReadRows(const fs::path& path) {
  std::ifstream in(path);
  Require(in.good(), path.string(), "", "file not found");
  std::vector<std::vector<double>> rows;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    std::istringstream words(line);
    std::vector<double> row;
    std::string word;
    while (words >> word) {
      char* end = nullptr;
      const double v = std::strtod(word.c_str(), &end);
      Require(*end == '\0' && std::isfinite(v), path.string(), "line " + std::to_string(number),
              "'" + word + "' is not a finite number");
      row.push_back(v);
    }
    if (!row.empty()) rows.push_back(std::move(row));
  }
  return rows;
}

void RequireShape(const std::vector<std::vector<double>>& rows, size_t n, const fs::path& path) {
  const std::string shape = std::to_string(n) + "×" + std::to_string(n);
  Require(rows.size() == n, path.string(), "rows",
          "expected a " + shape + " matrix, got " + std::to_string(rows.size()) + " rows");
  for (size_t r = 0; r < n; ++r) {
    Require(rows[r].size() == n, path.string(), "row " + std::to_string(r + 1),
            "expected " + std::to_string(n) + " numbers, got " + std::to_string(rows[r].size()));
  }
}

// The number in "<prefix><digits><suffix>", or -1.
int NumberIn(const std::string& name, const std::regex& pattern) {
  std::smatch m;
  if (!std::regex_match(name, m, pattern)) return -1;
  return m[1].length() > 6 ? -1 : std::stoi(m[1]);
}

}  // namespace

void ThreeDMatchOptions::Check() const {
  if (src.empty()) throw UsageError("SRC", "is required");
  if (!(depth_scale > 0)) throw UsageError("--depth-scale", "expected > 0");
  if (!(frame_rate > 0)) throw UsageError("--frame-rate", "expected > 0");
  if (!(min_range >= 0 && max_range > min_range)) {
    throw UsageError("--max-range", "expected 0 <= min-range < max-range");
  }
}

PinholeCamera ReadThreeDMatchIntrinsics(const fs::path& path) {
  const auto k = ReadRows(path);
  RequireShape(k, 3, path);
  Require(k[0][1] == 0 && k[1][0] == 0 && k[2][0] == 0 && k[2][1] == 0 && k[2][2] == 1,
          path.string(), "K", "expected [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");
  PinholeCamera c;
  c.fx = k[0][0];
  c.cx = k[0][2];
  c.fy = k[1][1];
  c.cy = k[1][2];
  return c;
}

Transform ReadThreeDMatchPose(const fs::path& path) {
  const auto rows = ReadRows(path);
  RequireShape(rows, 4, path);
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) M(r, c) = rows[r][c];
  }
  Require((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() <= 1e-6, path.string(),
          "row 4", "expected 0 0 0 1 (a rigid transform)");
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  Require((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() <= 1e-3 && R.determinant() > 0,
          path.string(), "rotation", "the upper-left 3×3 is not a rotation (not rigid)");
  return MakeTransform(M.topRightCorner<3, 1>(), Eigen::Quaterniond(R));
}

double ThreeDMatchStamp(int seq, int frame, double frame_rate) {
  return 1000.0 * seq + frame / frame_rate;
}

void ImportThreeDMatch(const ThreeDMatchOptions& options, app::StageContext& ctx) {
  const fs::path src = options.src;
  Require(fs::is_directory(src), src.string(), "", "not a directory");
  PinholeCamera camera = ReadThreeDMatchIntrinsics(src / "camera-intrinsics.txt");
  ctx.run->AddArtifact(db::Role::kIn, src / "camera-intrinsics.txt");

  // Sequences and frames by number: directory order is unspecified.
  const std::regex seq_pattern("seq-([0-9]+)");
  const std::regex frame_pattern("frame-([0-9]+)\\.color\\.png");
  std::map<int, fs::path> sequences;
  for (const auto& e : fs::directory_iterator(src)) {
    const int n = NumberIn(e.path().filename().string(), seq_pattern);
    if (n < 0 || !e.is_directory()) continue;
    Require(sequences.emplace(n, e.path()).second, e.path().string(), "",
            "two sequence folders have the number " + std::to_string(n));
  }
  Require(!sequences.empty(), src.string(), "seq-*", "no sequence folder");

  std::unique_ptr<FlightImport> flight;
  for (const auto& [seq, dir] : sequences) {
    std::map<int, std::string> frames;
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      const int n = NumberIn(name, frame_pattern);
      if (n < 0) continue;
      const std::string stem = name.substr(0, name.size() - std::string(".color.png").size());
      Require(frames.emplace(n, stem).second, e.path().string(), "",
              "two frames have the number " + std::to_string(n));
    }
    for (const auto& [number, stem] : frames) {
      const fs::path rgb = dir / (stem + ".color.png");
      const fs::path depth = dir / (stem + ".depth.png");
      const fs::path pose = dir / (stem + ".pose.txt");
      Require(fs::exists(depth), depth.string(), "", "file not found (every frame needs one)");
      Require(number / options.frame_rate < 1000, rgb.string(), "frame number",
              "too large for the synthetic stamps (1000 s per sequence)");
      if (!flight) {
        // The intrinsics file has no image size: the first colour image gives it.
        const ImageU8 first = io::ReadPngRgb(rgb);
        camera.width = first.width;
        camera.height = first.height;
        camera.depth_scale = options.depth_scale;
        camera.min_range = options.min_range;
        camera.max_range = options.max_range;
        flight = std::make_unique<FlightImport>(ctx, camera);
      }
      io::FlightFrame frame;
      frame.time = ThreeDMatchStamp(seq, number, options.frame_rate);
      frame.timestamp = io::FormatTimestamp(frame.time);
      frame.T_W_C = ReadThreeDMatchPose(pose);
      frame.iteration = static_cast<int>(flight->size());
      ctx.run->AddArtifact(db::Role::kIn, pose);
      flight->AddFrame(frame, rgb, depth);
    }
  }
  Require(flight != nullptr, src.string(), "seq-*/frame-*.color.png", "no frame found");
  flight->Commit();
}

}  // namespace semexp::import
