#include "pipeline/import/camera_file.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"

namespace semexp::import {
namespace {

// Integers (sizes, rows, cols) beyond this are no camera's, and would not fit an int.
constexpr double kMaxInteger = 1 << 30;

// fx, fy, cx, cy of a row-major 3×3 K; anything but a plain pinhole matrix is refused.
void SetMatrix(PinholeCamera& camera, const std::vector<double>& k, const std::string& file,
               const std::string& field) {
  Require(k.size() == 9, file, field, "expected 9 values (3×3), got " + std::to_string(k.size()));
  for (double v : k) Require(std::isfinite(v), file, field, "expected finite numbers");
  Require(k[1] == 0 && k[3] == 0 && k[6] == 0 && k[7] == 0 && k[8] == 1, file, field,
          "expected [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");
  camera.fx = k[0];
  camera.cx = k[2];
  camera.fy = k[4];
  camera.cy = k[5];
}

void RequireNoDistortion(const std::vector<double>& d, const std::string& file,
                         const std::string& field) {
  for (double v : d) {
    Require(v == 0, file, field,
            "non-zero distortion is not supported (semexp does not undistort); undistort the "
            "images first or give zero coefficients");
  }
}

// --- every kind, parsed by yaml-cpp ---

double Number(const YAML::Node& node, const std::string& file, const std::string& field) {
  Require(node && node.IsScalar(), file, field, "expected a number");
  try {
    return node.as<double>();
  } catch (const YAML::Exception&) {
    throw Error(file, field, "expected a number");
  }
}

int Integer(const YAML::Node& node, const std::string& file, const std::string& field) {
  const double v = Number(node, file, field);
  Require(v == std::floor(v) && std::abs(v) <= kMaxInteger, file, field, "expected an integer");
  return static_cast<int>(v);
}

std::vector<double> Data(const YAML::Node& matrix, const std::string& file,
                         const std::string& field) {
  Require(matrix.IsMap() && matrix["data"] && matrix["data"].IsSequence(), file, field + ".data",
          "expected {rows, cols, data: [...]}");
  std::vector<double> values;
  const YAML::Node data = matrix["data"];
  for (size_t i = 0; i < data.size(); ++i) {
    values.push_back(Number(data[i], file, field + ".data[" + std::to_string(i) + "]"));
  }
  if (matrix["rows"] && matrix["cols"]) {
    const int64_t n = int64_t{Integer(matrix["rows"], file, field + ".rows")} *
                      Integer(matrix["cols"], file, field + ".cols");
    Require(n == static_cast<int64_t>(values.size()), file, field,
            "rows × cols does not match the number of data values");
  }
  return values;
}

// ORB-SLAM / slambook settings files (OpenCV FileStorage): scalar Camera.* keys.
void ReadOrbSlam(const YAML::Node& root, const std::string& file, PinholeCamera& camera) {
  camera.fx = Number(root["Camera.fx"], file, "Camera.fx");
  camera.fy = Number(root["Camera.fy"], file, "Camera.fy");
  camera.cx = Number(root["Camera.cx"], file, "Camera.cx");
  camera.cy = Number(root["Camera.cy"], file, "Camera.cy");
  camera.width = Integer(root["Camera.width"], file, "Camera.width");
  camera.height = Integer(root["Camera.height"], file, "Camera.height");
  for (const char* key : {"Camera.k1", "Camera.k2", "Camera.p1", "Camera.p2", "Camera.k3"}) {
    if (root[key]) RequireNoDistortion({Number(root[key], file, key)}, file, key);
  }
}

void ReadYaml(const std::string& text, const std::string& file, bool opencv,
              PinholeCamera& camera) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(file, "line " + std::to_string(e.mark.line + 1), "not valid YAML");
  }
  Require(root.IsMap(), file, "", "expected a YAML mapping");
  if (opencv && !root["camera_matrix"]) {
    Require(static_cast<bool>(root["Camera.fx"]), file, "camera_matrix",
            "expected camera_matrix (OpenCV) or Camera.fx (ORB-SLAM style)");
    ReadOrbSlam(root, file, camera);
    return;
  }
  // ROS camera_calibration_parsers, or OpenCV's !!opencv-matrix {rows, cols, dt, data}.
  if (root["camera_matrix"]) {
    SetMatrix(camera, Data(root["camera_matrix"], file, "camera_matrix"), file, "camera_matrix");
    camera.width = Integer(root["image_width"], file, "image_width");
    camera.height = Integer(root["image_height"], file, "image_height");
    if (root["distortion_coefficients"]) {
      RequireNoDistortion(Data(root["distortion_coefficients"], file, "distortion_coefficients"),
                          file, "distortion_coefficients");
    }
    return;
  }
  const YAML::Node block = root["camera"] ? root["camera"] : root;
  const std::string prefix = root["camera"] ? "camera." : "";
  Require(block.IsMap() && block["fx"], file, prefix + "fx",
          "expected a ROS calibration (camera_matrix) or a flight.yaml camera block");
  camera.width = Integer(block["width"], file, prefix + "width");
  camera.height = Integer(block["height"], file, prefix + "height");
  camera.fx = Number(block["fx"], file, prefix + "fx");
  camera.fy = Number(block["fy"], file, prefix + "fy");
  camera.cx = Number(block["cx"], file, prefix + "cx");
  camera.cy = Number(block["cy"], file, prefix + "cy");
}

}  // namespace

PinholeCamera ReadCameraFile(const fs::path& path, PinholeCamera base) {
  Require(fs::is_regular_file(path), path.string(), "", "file not found");
  const std::string text = ReadFile(path);
  // OpenCV FileStorage files are YAML but for their first line, "%YAML:1.0", which yaml-cpp
  // refuses as a directive; without it yaml-cpp reads them (!!opencv-matrix is a tag like any
  // other). OpenCV's own reader is not used: under fuzzing it threw std::length_error, and
  // allocated whatever rows × cols claimed (tests/fuzz/regressions/camera).
  const bool opencv = text.rfind("%YAML:", 0) == 0;
  if (opencv) {
    const size_t eol = text.find('\n');
    // Keep the line break so that YAML errors name the file's own line numbers.
    ReadYaml(eol == std::string::npos ? std::string() : text.substr(eol), path.string(), true,
             base);
  } else {
    ReadYaml(text, path.string(), false, base);
  }
  base.Check(path.string());
  return base;
}

}  // namespace semexp::import
