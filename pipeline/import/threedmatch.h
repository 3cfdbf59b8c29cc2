#pragma once

#include <filesystem>
#include <string>

#include "pipeline/core/camera.h"
#include "pipeline/core/pose.h"

namespace semexp::app {
struct StageContext;
}

namespace semexp::import {

namespace fs = std::filesystem;

// Options of `semexp-import 3dmatch` (schemas/import.md).
struct ThreeDMatchOptions {
  std::string src;            // the scene folder: camera-intrinsics.txt, seq-NN/frame-NNNNNN.*
  double depth_scale = 1000;  // depth PNG value per metre (3DMatch: millimetres)
  double frame_rate = 30;     // synthetic stamps: 1000 s × seq number + frame number / frame_rate
  double min_range = 0.3;     // flight.yaml min_range: nearer depth is not mapped
  double max_range = 5.0;     // flight.yaml max_range: the mapping range (the paper's 5 m)

  // Throws UsageError naming the option.
  void Check() const;
};

// camera-intrinsics.txt: a 3×3 K (whitespace separated, rows); size is not in the file.
PinholeCamera ReadThreeDMatchIntrinsics(const fs::path& path);

// frame-NNNNNN.pose.txt: 4 rows of 4 numbers, camera-to-world (T_W_C). Refuses another shape,
// non-finite values, a bottom row other than 0 0 0 1 and a non-rotation (‖RᵀR − I‖ > 1e-3 or
// det R < 0); the rotation is re-orthonormalised (files keep 6 digits).
Transform ReadThreeDMatchPose(const fs::path& path);

// The synthetic stamp of frame `frame` of sequence `seq` (seconds).
double ThreeDMatchStamp(int seq, int frame, double frame_rate);

// Imports SRC into RUN/flight (atomically): sequences by number, frames by number.
void ImportThreeDMatch(const ThreeDMatchOptions& options, app::StageContext& ctx);

}  // namespace semexp::import
