#pragma once

// The ROS 2 messages the importer reads, decoded from CDR. Field order is the .msg files'.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "pipeline/core/camera.h"
#include "pipeline/core/image.h"
#include "pipeline/core/pose.h"

namespace semexp::import::rosbag2 {

// Where a message came from, for errors: Error(file, field, ...) with field = "TOPIC message N".
struct MessageSource {
  std::string file;
  std::string field;
};

// std_msgs/msg/Header.
struct Header {
  int64_t stamp_ns = 0;  // builtin_interfaces/Time as nanoseconds
  std::string frame_id;
};

// sensor_msgs/msg/Image; `data` points into the serialized message.
struct ImageMsg {
  Header header;
  uint32_t height = 0;
  uint32_t width = 0;
  std::string encoding;  // rgb8, bgr8, mono8, 16UC1, 32FC1, ...
  bool is_bigendian = false;
  uint32_t step = 0;  // bytes per row
  std::span<const uint8_t> data;
};

// sensor_msgs/msg/CameraInfo.
struct CameraInfoMsg {
  Header header;
  uint32_t height = 0;
  uint32_t width = 0;
  std::string distortion_model;
  std::vector<double> d;
  std::array<double, 9> k{};   // row-major intrinsics
  std::array<double, 9> r{};   // rectification rotation
  std::array<double, 12> p{};  // projection
  uint32_t binning_x = 0;
  uint32_t binning_y = 0;
  uint32_t roi_x_offset = 0, roi_y_offset = 0, roi_height = 0, roi_width = 0;
  bool roi_do_rectify = false;
};

// A stamped pose: geometry_msgs/msg/PoseStamped (also the pose of PoseWithCovarianceStamped and
// nav_msgs/msg/Odometry). T_F_X maps the posed frame X into header.frame_id F.
struct PoseMsg {
  Header header;
  Transform T_F_X = Transform::Identity();
};

// geometry_msgs/msg/TransformStamped: T_parent_child, parent = header.frame_id.
struct TransformMsg {
  Header header;
  std::string child_frame_id;
  Transform T_parent_child = Transform::Identity();
};

// Pose message types DecodePose accepts.
bool IsPoseType(const std::string& type);

ImageMsg DecodeImage(std::span<const uint8_t> data, const MessageSource& source);
CameraInfoMsg DecodeCameraInfo(std::span<const uint8_t> data, const MessageSource& source);
PoseMsg DecodePose(const std::string& type, std::span<const uint8_t> data,
                   const MessageSource& source);
std::vector<TransformMsg> DecodeTfMessage(std::span<const uint8_t> data,
                                          const MessageSource& source);

// Encodings the importer turns into a flight's colour and depth images.
bool IsColorEncoding(const std::string& encoding);  // rgb8, bgr8, rgba8, bgra8, mono8
bool IsDepthEncoding(const std::string& encoding);  // 16UC1, mono16 (mm), 32FC1 (m)

// 8-bit RGB from a colour image; throws Error(source) for other encodings or short data.
ImageU8 ToRgb(const ImageMsg& image, const MessageSource& source);
// 16-bit depth PNG values: 16UC1/mono16 as stored (mm, depth_scale 1000), 32FC1 metres times
// `float_depth_scale` (NaN, inf, ≤ 0 and out of range → 0).
ImageU16 ToDepth(const ImageMsg& image, double float_depth_scale, const MessageSource& source);
// The depth_scale (value per metre) a depth encoding gives the flight.
double DepthScaleOf(const std::string& encoding, double float_depth_scale);

// Intrinsics from k (fx = k[0], fy = k[4], cx = k[2], cy = k[5]) and the image size.
PinholeCamera CameraFromInfo(const CameraInfoMsg& info);

}  // namespace semexp::import::rosbag2
