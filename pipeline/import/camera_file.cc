#include "pipeline/import/camera_file.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdint>
#include <opencv2/core.hpp>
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

// --- OpenCV FileStorage (%YAML:1.0, !!opencv-matrix) ---

std::vector<double> MatValues(const cv::FileNode& node, const std::string& file,
                              const std::string& field) {
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception&) {  // e.g. rows × cols that do not match the data
    throw Error(file, field, "expected an !!opencv-matrix (rows, cols, dt, data)");
  }
  std::vector<double> values;
  if (m.empty()) return values;
  m.convertTo(m, CV_64F);
  m = m.reshape(1, 1);
  values.assign(m.begin<double>(), m.end<double>());
  return values;
}

int IntOf(const cv::FileNode& node, const std::string& file, const std::string& field) {
  Require(!node.empty() && (node.isReal() || node.isInt()), file, field, "expected a number");
  const double v = node.real();
  Require(v == std::floor(v) && std::abs(v) <= kMaxInteger, file, field, "expected an integer");
  return static_cast<int>(v);
}

void ReadOpenCv(const fs::path& path, PinholeCamera& camera) {
  const std::string file = path.string();
  cv::FileStorage fs_in;
  try {
    fs_in.open(file, cv::FileStorage::READ);
  } catch (const cv::Exception&) {
    throw Error(file, "", "not a readable OpenCV YAML file");
  }
  Require(fs_in.isOpened(), file, "", "not a readable OpenCV YAML file");
  const cv::FileNode root = fs_in.root();
  if (!root["camera_matrix"].empty()) {
    SetMatrix(camera, MatValues(root["camera_matrix"], file, "camera_matrix"), file,
              "camera_matrix");
    camera.width = IntOf(root["image_width"], file, "image_width");
    camera.height = IntOf(root["image_height"], file, "image_height");
    if (!root["distortion_coefficients"].empty()) {
      RequireNoDistortion(
          MatValues(root["distortion_coefficients"], file, "distortion_coefficients"), file,
          "distortion_coefficients");
    }
    return;
  }
  // ORB-SLAM / slambook settings files: scalar Camera.* keys.
  Require(!root["Camera.fx"].empty(), file, "camera_matrix",
          "expected camera_matrix (OpenCV) or Camera.fx (ORB-SLAM style)");
  auto real = [&](const char* key) {
    const cv::FileNode n = root[key];
    Require(!n.empty() && (n.isReal() || n.isInt()), file, key, "expected a number");
    return n.real();
  };
  camera.fx = real("Camera.fx");
  camera.fy = real("Camera.fy");
  camera.cx = real("Camera.cx");
  camera.cy = real("Camera.cy");
  camera.width = IntOf(root["Camera.width"], file, "Camera.width");
  camera.height = IntOf(root["Camera.height"], file, "Camera.height");
  for (const char* key : {"Camera.k1", "Camera.k2", "Camera.p1", "Camera.p2", "Camera.k3"}) {
    if (!root[key].empty()) RequireNoDistortion({real(key)}, file, key);
  }
}

// --- yaml-cpp: ROS calibration and flight.yaml ---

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

void ReadYaml(const fs::path& path, PinholeCamera& camera) {
  const std::string file = path.string();
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw Error(file, "line " + std::to_string(e.mark.line + 1), "not valid YAML");
  }
  Require(root.IsMap(), file, "", "expected a YAML mapping");
  if (root["camera_matrix"]) {  // ROS camera_calibration_parsers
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
  // yaml-cpp rejects OpenCV's "%YAML:1.0" directive and !!opencv-matrix tags.
  if (text.rfind("%YAML:", 0) == 0) {
    ReadOpenCv(path, base);
  } else {
    ReadYaml(path, base);
  }
  base.Check(path.string());
  return base;
}

}  // namespace semexp::import
