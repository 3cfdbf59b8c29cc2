#pragma once

// semexp-import rosbag2: a ROS 2 bag (db3 or MCAP) → RUN/flight, without ROS
// (schemas/import_rosbag2.md).

#include <string>

#include <CLI/CLI.hpp>

#include "pipeline/app/stage.h"

namespace semexp::import {

struct Rosbag2Options {
  std::string bag;          // BAG: bag directory (metadata.yaml + storage) or one .db3 / .mcap
  std::string rgb_topic;    // --rgb-topic: colour sensor_msgs/msg/Image; empty = the only one
  std::string depth_topic;  // --depth-topic: depth sensor_msgs/msg/Image; empty = the only one
  std::string info_topic;   // --info-topic: sensor_msgs/msg/CameraInfo; empty = the only one
  std::string pose_topic;   // --pose-topic: PoseStamped (or WithCovariance, Odometry) of the camera
  std::string tf_parent;    // --tf-parent: world frame for poses from TF (with --tf-child)
  std::string tf_child;     // --tf-child: the camera optical frame (x right, y down, z forward)
  double max_dt = 0.02;     // --max-dt: largest rgb/depth header stamp difference paired, seconds
  double max_pose_gap = 0.5;          // --max-pose-gap: largest gap between the two pose/TF
                                      // samples a frame's pose is interpolated between, seconds
  double float_depth_scale = 1000.0;  // --float-depth-scale: PNG value per metre for 32FC1 depth
  double min_range = 0.3;             // --min-range: flight.yaml camera.min_range, metres
  double max_range = 5.0;             // --max-range: flight.yaml camera.max_range, metres

  // Throws UsageError naming the option.
  void Check() const;
};

void AddRosbag2Options(CLI::App& sub, Rosbag2Options& options);

// Reads the bag (two passes: stamps, poses and intrinsics first, then the paired images) and
// writes RUN/flight through a staging directory, its frames into run.db and the bag files as
// input artifacts. Throws Error naming the bag file, the topic and the message index.
void ImportRosbag2(const Rosbag2Options& options, app::StageContext& ctx);

}  // namespace semexp::import
