#include "pipeline/io/trajectory.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "pipeline/core/error.h"

namespace semexp::io {
namespace {

constexpr double kUnitTolerance = 1e-3;
constexpr std::array<const char*, 8> kColumns = {"timestamp", "tx", "ty", "tz",
                                                 "qx",        "qy", "qz", "qw"};

double ParseNumber(const std::string& text, const std::string& file, const std::string& where,
                   const char* column) {
  size_t used = 0;
  double value = NAN;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  Require(used == text.size() && std::isfinite(value), file, where + " " + column,
          "expected a finite number, got '" + text + "'");
  return value;
}

// Parses the 8 columns of one TUM line (already split); `where` names it in errors.
StampedPose ParseColumns(const std::vector<std::string>& cols, const std::string& file,
                         const std::string& where) {
  Require(
      cols.size() == kColumns.size(), file, where,
      "expected 8 columns 'timestamp tx ty tz qx qy qz qw', got " + std::to_string(cols.size()));
  std::array<double, 8> v{};
  for (size_t i = 0; i < v.size(); ++i) v[i] = ParseNumber(cols[i], file, where, kColumns[i]);
  const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
  Require(std::abs(q.norm() - 1.0) <= kUnitTolerance, file, where + " qx qy qz qw",
          "expected a unit quaternion, norm is " + std::to_string(q.norm()));
  StampedPose pose;
  pose.timestamp = cols[0];
  pose.time = v[0];
  pose.T_W_C = MakeTransform({v[1], v[2], v[3]}, q);
  return pose;
}

std::vector<std::string> SplitColumns(std::string line) {
  for (char& c : line) {
    if (c == ',' || c == '\t' || c == '\r') c = ' ';
  }
  std::istringstream ss(line);
  std::vector<std::string> cols;
  for (std::string col; ss >> col;) cols.push_back(col);
  return cols;
}

}  // namespace

Transform RoundTripTum(const Transform& T_W_C) {
  return ParseColumns(SplitColumns(FormatTumLine("0", T_W_C)), "", "pose").T_W_C;
}

std::vector<StampedPose> ReadTumTrajectory(const fs::path& path) {
  std::ifstream in(path);
  Require(in.good(), path.string(), "", "cannot open trajectory");
  std::vector<StampedPose> poses;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::vector<std::string> cols = SplitColumns(line);
    if (cols.empty() || cols[0][0] == '#') continue;
    const std::string where = "line " + std::to_string(line_no);
    StampedPose pose = ParseColumns(cols, path.string(), where);
    Require(poses.empty() || pose.time > poses.back().time, path.string(), where + " timestamp",
            "timestamps must increase strictly (" + pose.timestamp + " after " +
                (poses.empty() ? "" : poses.back().timestamp) + ")");
    poses.push_back(std::move(pose));
  }
  Require(!poses.empty(), path.string(), "", "trajectory has no poses");
  return poses;
}

std::string FormatTumLine(const std::string& timestamp, const Transform& T_W_C) {
  Eigen::Quaterniond q(T_W_C.rotation());
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1;  // one canonical sign: identical poses, identical text
  const Eigen::Vector3d t = T_W_C.translation();
  std::array<char, 256> buf{};
  std::snprintf(buf.data(), buf.size(), "%s %.6f %.6f %.6f %.9f %.9f %.9f %.9f", timestamp.c_str(),
                t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
  return buf.data();
}

std::string FormatTimestamp(double seconds) {
  std::array<char, 64> buf{};
  std::snprintf(buf.data(), buf.size(), "%.6f", seconds);
  return buf.data();
}

}  // namespace semexp::io
