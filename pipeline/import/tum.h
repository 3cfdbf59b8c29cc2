#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/core/camera.h"

namespace semexp::app {
struct StageContext;
}

namespace semexp::import {

namespace fs = std::filesystem;

// Options of `semexp-import tum` (schemas/import.md).
struct TumOptions {
  std::string src;       // the TUM RGB-D sequence folder (rgb.txt, depth.txt, groundtruth.txt)
  std::string camera;    // camera file (camera_file.h); exclusive with `preset`
  std::string preset;    // fr1 | fr2 | fr3: TUM's published intrinsics of that Kinect
  double max_dt = 0.02;  // rgb–depth pairs need |Δt| < max_dt seconds (associate.py default)
  double max_pose_gap = 0.25;  // no pose between ground-truth samples further apart (s)
  double depth_scale = 5000;   // depth PNG value per metre (TUM: 5000)
  double min_range = 0.3;      // flight.yaml min_range: nearer depth is not mapped (Kinect ≈ 0.5)
  double max_range = 5.0;      // flight.yaml max_range: the mapping range (the paper's 5 m)

  // The camera of the flight: preset or camera file, with depth_scale and ranges.
  PinholeCamera Camera() const;
  // Throws UsageError naming the option.
  void Check() const;
};

// TUM's intrinsics of freiburg1/2/3 (640×480); throws UsageError for another name.
PinholeCamera TumPreset(const std::string& name);

// One line of rgb.txt / depth.txt.
struct TumEntry {
  double stamp = 0;
  std::string stamp_text;  // as written
  std::string file;        // relative to the sequence folder
};
// Reads a TUM listing (`timestamp filename`, '#' comments, blank lines); errors name file:line.
std::vector<TumEntry> ReadTumListing(const fs::path& path);

// rgb–depth association as TUM's associate.py: every pair with |a − b| < max_dt is a candidate,
// candidates are taken greedily by increasing |a − b| (ties: smaller a, then smaller b), each
// stamp at most once; the result is sorted by rgb stamp. Pairs of indices {rgb, depth}.
std::vector<std::pair<size_t, size_t>> Associate(const std::vector<double>& rgb,
                                                 const std::vector<double>& depth, double max_dt);

// Imports SRC into RUN/flight (atomically) and records frames and artifacts.
void ImportTum(const TumOptions& options, app::StageContext& ctx);

}  // namespace semexp::import
