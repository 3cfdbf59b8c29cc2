#include "pipeline/import/rosbag2/messages.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include "pipeline/core/error.h"
#include "pipeline/import/rosbag2/cdr.h"
#include "pipeline/io/flight.h"

namespace semexp::import::rosbag2 {

namespace {

CdrReader Reader(std::span<const uint8_t> data, const MessageSource& source) {
  return CdrReader(data, source.file, source.field);
}

Header ReadHeader(CdrReader& cdr) {
  Header header;
  const int32_t sec = cdr.I32("header.stamp.sec");
  const uint32_t nanosec = cdr.U32("header.stamp.nanosec");
  if (nanosec >= 1000000000u)
    cdr.Fail("header.stamp.nanosec " + std::to_string(nanosec) + " ≥ 1e9");
  header.stamp_ns = int64_t{sec} * 1000000000 + nanosec;
  header.frame_id = cdr.String("header.frame_id");
  return header;
}

// geometry_msgs Vector3/Point then Quaternion (x, y, z, w): a rigid transform.
Transform ReadTranslationRotation(CdrReader& cdr, const char* what) {
  Eigen::Vector3d t;
  for (int i = 0; i < 3; ++i) t[i] = cdr.F64(what);
  double q[4];
  for (double& v : q) v = cdr.F64(what);
  const Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);
  const double norm = quat.norm();
  if (!t.allFinite() || !std::isfinite(norm) || norm < 1e-6) {
    cdr.Fail(std::string(what) + ": non-finite translation or zero quaternion");
  }
  return MakeTransform(t, quat);
}

}  // namespace

bool IsPoseType(const std::string& type) {
  return type == "geometry_msgs/msg/PoseStamped" ||
         type == "geometry_msgs/msg/PoseWithCovarianceStamped" || type == "nav_msgs/msg/Odometry";
}

ImageMsg DecodeImage(std::span<const uint8_t> data, const MessageSource& source) {
  CdrReader cdr = Reader(data, source);
  ImageMsg image;
  image.header = ReadHeader(cdr);
  image.height = cdr.U32("height");
  image.width = cdr.U32("width");
  image.encoding = cdr.String("encoding");
  image.is_bigendian = cdr.Bool("is_bigendian");
  image.step = cdr.U32("step");
  image.data = cdr.Bytes(cdr.SequenceLength(1, "data"), "data");
  return image;
}

CameraInfoMsg DecodeCameraInfo(std::span<const uint8_t> data, const MessageSource& source) {
  CdrReader cdr = Reader(data, source);
  CameraInfoMsg info;
  info.header = ReadHeader(cdr);
  info.height = cdr.U32("height");
  info.width = cdr.U32("width");
  info.distortion_model = cdr.String("distortion_model");
  info.d.resize(cdr.SequenceLength(8, "d"));
  for (double& v : info.d) v = cdr.F64("d");
  for (double& v : info.k) v = cdr.F64("k");
  for (double& v : info.r) v = cdr.F64("r");
  for (double& v : info.p) v = cdr.F64("p");
  info.binning_x = cdr.U32("binning_x");
  info.binning_y = cdr.U32("binning_y");
  info.roi_x_offset = cdr.U32("roi.x_offset");
  info.roi_y_offset = cdr.U32("roi.y_offset");
  info.roi_height = cdr.U32("roi.height");
  info.roi_width = cdr.U32("roi.width");
  info.roi_do_rectify = cdr.Bool("roi.do_rectify");
  return info;
}

PoseMsg DecodePose(const std::string& type, std::span<const uint8_t> data,
                   const MessageSource& source) {
  CdrReader cdr = Reader(data, source);
  if (!IsPoseType(type)) cdr.Fail("type " + type + " carries no pose");
  PoseMsg pose;
  pose.header = ReadHeader(cdr);
  if (type == "nav_msgs/msg/Odometry") cdr.String("child_frame_id");
  pose.T_F_X = ReadTranslationRotation(cdr, "pose");
  return pose;  // covariance and twist follow; not needed
}

std::vector<TransformMsg> DecodeTfMessage(std::span<const uint8_t> data,
                                          const MessageSource& source) {
  CdrReader cdr = Reader(data, source);
  // A TransformStamped takes at least 4+4+4+4+4+56 bytes (stamp, two strings, padding, 7 doubles).
  const uint32_t n = cdr.SequenceLength(76, "transforms");
  std::vector<TransformMsg> transforms(n);
  for (TransformMsg& tf : transforms) {
    tf.header = ReadHeader(cdr);
    tf.child_frame_id = cdr.String("child_frame_id");
    tf.T_parent_child = ReadTranslationRotation(cdr, "transform");
  }
  return transforms;
}

bool IsColorEncoding(const std::string& e) {
  return e == "rgb8" || e == "bgr8" || e == "rgba8" || e == "bgra8" || e == "mono8";
}

bool IsDepthEncoding(const std::string& e) { return e == "16UC1" || e == "mono16" || e == "32FC1"; }

double DepthScaleOf(const std::string& encoding, double float_depth_scale) {
  return encoding == "32FC1" ? float_depth_scale : 1000.0;  // 16-bit ROS depth is millimetres
}

namespace {

// Checks step and data size for `bytes_per_pixel`; returns the row pitch.
size_t CheckLayout(const ImageMsg& image, size_t bytes_per_pixel, const MessageSource& source) {
  const size_t row = size_t{image.width} * bytes_per_pixel;
  Require(image.width > 0 && image.height > 0, source.file, source.field,
          "empty image (" + std::to_string(image.width) + "x" + std::to_string(image.height) + ")");
  Require(image.step >= row, source.file, source.field + " step",
          std::to_string(image.step) + " < width × " + std::to_string(bytes_per_pixel));
  Require(image.data.size() >= size_t{image.step} * (image.height - 1) + row, source.file,
          source.field + " data",
          std::to_string(image.data.size()) + " bytes, expected step × height = " +
              std::to_string(size_t{image.step} * image.height));
  return image.step;
}

}  // namespace

ImageU8 ToRgb(const ImageMsg& image, const MessageSource& source) {
  const std::string& e = image.encoding;
  Require(IsColorEncoding(e), source.file, source.field + " encoding",
          "unsupported colour encoding '" + e + "' (expected rgb8, bgr8, rgba8, bgra8, mono8)");
  const size_t bpp = e == "mono8" ? 1 : (e == "rgb8" || e == "bgr8") ? 3 : 4;
  const bool bgr = e == "bgr8" || e == "bgra8";
  const size_t step = CheckLayout(image, bpp, source);
  const int w = static_cast<int>(image.width), h = static_cast<int>(image.height);
  ImageU8 rgb(w, h, 3);
  for (int y = 0; y < h; ++y) {
    const uint8_t* row = image.data.data() + step * y;
    for (int x = 0; x < w; ++x) {
      const uint8_t* px = row + bpp * x;
      for (int c = 0; c < 3; ++c) {
        rgb.at(x, y, c) = bpp == 1 ? px[0] : px[bgr ? 2 - c : c];
      }
    }
  }
  return rgb;
}

ImageU16 ToDepth(const ImageMsg& image, double float_depth_scale, const MessageSource& source) {
  const std::string& e = image.encoding;
  Require(IsDepthEncoding(e), source.file, source.field + " encoding",
          "unsupported depth encoding '" + e + "' (expected 16UC1, mono16, 32FC1)");
  const bool is_float = e == "32FC1";
  const size_t bpp = is_float ? 4 : 2;
  const size_t step = CheckLayout(image, bpp, source);
  // Message byte order → host order: swap when they differ.
  const bool swap = image.is_bigendian != (std::endian::native == std::endian::big);
  const int w = static_cast<int>(image.width), h = static_cast<int>(image.height);
  ImageU16 depth(w, h, 1);
  for (int y = 0; y < h; ++y) {
    const uint8_t* row = image.data.data() + step * y;
    for (int x = 0; x < w; ++x) {
      uint8_t b[4];
      std::memcpy(b, row + bpp * x, bpp);
      if (swap) std::reverse(b, b + bpp);
      if (is_float) {
        float metres;
        std::memcpy(&metres, b, 4);
        depth.at(x, y) = EncodeDepth(metres, float_depth_scale);
      } else {
        uint16_t value;
        std::memcpy(&value, b, 2);
        depth.at(x, y) = value;
      }
    }
  }
  return depth;
}

PinholeCamera CameraFromInfo(const CameraInfoMsg& info) {
  PinholeCamera camera;
  camera.width = static_cast<int>(info.width);
  camera.height = static_cast<int>(info.height);
  camera.fx = info.k[0];
  camera.fy = info.k[4];
  camera.cx = info.k[2];
  camera.cy = info.k[5];
  return camera;
}

}  // namespace semexp::import::rosbag2
