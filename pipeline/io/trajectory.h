#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/core/pose.h"

namespace semexp::io {

namespace fs = std::filesystem;

// One line of a TUM trajectory: `timestamp tx ty tz qx qy qz qw`, T_W_C with camera optical axes.
struct StampedPose {
  std::string timestamp;  // as written, so file names and listings round-trip exactly
  double time = 0;        // the timestamp as a number (seconds)
  Transform T_W_C = Transform::Identity();
};

// Reads a TUM trajectory (spaces or commas; '#' comments and blank lines skipped). Rejects a wrong
// column count, non-finite numbers, non-unit quaternions (|‖q‖ − 1| > 1e-3) and timestamps that
// do not increase strictly; errors name the file and line.
std::vector<StampedPose> ReadTumTrajectory(const fs::path& path);

// The TUM line of a pose: timestamp, position (6 decimals), quaternion (9 decimals, qw >= 0).
std::string FormatTumLine(const std::string& timestamp, const Transform& T_W_C);

// The pose as a flight stores it: FormatTumLine then parsed back (position to 6 decimals,
// quaternion to 9, normalised). The explore loop flies these poses so that the offline chain,
// which reads groundtruth.txt, sees exactly what the loop saw.
Transform RoundTripTum(const Transform& T_W_C);

// A timestamp as flights write it: seconds with 6 decimals.
std::string FormatTimestamp(double seconds);

}  // namespace semexp::io
