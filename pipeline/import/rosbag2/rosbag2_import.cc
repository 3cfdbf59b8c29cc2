#include "pipeline/import/rosbag2/rosbag2_import.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <set>

#include "pipeline/app/record_frames.h"
#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"
#include "pipeline/import/poses.h"
#include "pipeline/import/rosbag2/bag.h"
#include "pipeline/import/rosbag2/messages.h"
#include "pipeline/import/rosbag2/tf.h"
#include "pipeline/io/flight.h"
#include "pipeline/io/run_layout.h"

namespace semexp::import {

using namespace rosbag2;  // NOLINT: this file is the rosbag2 importer

void Rosbag2Options::Check() const {
  if (bag.empty()) throw UsageError("BAG", "is required");
  if (tf_parent.empty() != tf_child.empty()) {
    throw UsageError("--tf-parent", "--tf-parent and --tf-child go together");
  }
  if (!tf_parent.empty() && !pose_topic.empty()) {
    throw UsageError("--pose-topic", "give --pose-topic or --tf-parent/--tf-child, not both");
  }
  if (!(std::isfinite(max_dt) && max_dt >= 0)) throw UsageError("--max-dt", "expected >= 0");
  if (!(std::isfinite(max_pose_gap) && max_pose_gap > 0)) {
    throw UsageError("--max-pose-gap", "expected > 0");
  }
  if (!(std::isfinite(float_depth_scale) && float_depth_scale > 0)) {
    throw UsageError("--float-depth-scale", "expected > 0");
  }
  if (!(std::isfinite(min_range) && min_range >= 0 && std::isfinite(max_range) &&
        max_range > min_range)) {
    throw UsageError("--max-range", "expected 0 <= min-range < max-range");
  }
}

void AddRosbag2Options(CLI::App& sub, Rosbag2Options& o) {
  sub.add_option("BAG", o.bag, "Bag directory (metadata.yaml + .db3/.mcap) or one .db3/.mcap")
      ->required();
  sub.add_option("--rgb-topic", o.rgb_topic,
                 "Colour sensor_msgs/msg/Image topic (default: the only colour one)");
  sub.add_option("--depth-topic", o.depth_topic,
                 "Depth sensor_msgs/msg/Image topic, 16UC1 or 32FC1 (default: the only one)");
  sub.add_option("--info-topic", o.info_topic,
                 "sensor_msgs/msg/CameraInfo topic (default: the only one)");
  sub.add_option("--pose-topic", o.pose_topic,
                 "PoseStamped / PoseWithCovarianceStamped / Odometry of the camera optical frame "
                 "(default: the only one, unless --tf-parent)");
  sub.add_option("--tf-parent", o.tf_parent, "World frame: poses from /tf and /tf_static");
  sub.add_option("--tf-child", o.tf_child, "Camera optical frame for the TF poses");
  sub.add_option("--max-dt", o.max_dt, "Largest rgb/depth stamp difference paired, seconds");
  sub.add_option("--max-pose-gap", o.max_pose_gap,
                 "Largest gap between the pose samples a frame is interpolated between, seconds");
  sub.add_option("--float-depth-scale", o.float_depth_scale,
                 "Depth PNG value per metre for 32FC1 depth images");
  sub.add_option("--min-range", o.min_range, "flight.yaml camera.min_range, metres");
  sub.add_option("--max-range", o.max_range, "flight.yaml camera.max_range, metres");
}

namespace {

constexpr char kImageType[] = "sensor_msgs/msg/Image";
constexpr char kInfoType[] = "sensor_msgs/msg/CameraInfo";
constexpr char kTfType[] = "tf2_msgs/msg/TFMessage";

MessageSource SourceOf(const BagMessage& m) {
  return {m.file->string(), m.topic->name + " message " + std::to_string(m.index)};
}

// "<sec>.<nanosec, 9 digits>": exact, and a number as the flight listings need.
std::string FormatStamp(int64_t stamp_ns) {
  char text[40];
  std::snprintf(text, sizeof(text), "%lld.%09lld", static_cast<long long>(stamp_ns / 1000000000),
                static_cast<long long>(stamp_ns % 1000000000));
  return text;
}

std::string Join(const std::vector<std::string>& items) {
  if (items.empty()) return "(none)";
  std::string text;
  for (const std::string& item : items) text += (text.empty() ? "" : ", ") + item;
  return text;
}

// The topic `name` (checked to exist and to have an accepted type), or, when `name` is empty,
// the only topic among `candidates`.
std::string ResolveTopic(const Bag& bag, const std::string& name, const std::string& option,
                         const std::vector<std::string>& candidates, const std::string& what) {
  const std::string file = bag.path().string();
  if (!name.empty()) {
    const TopicInfo* topic = bag.FindTopic(name);
    Require(topic != nullptr, file, option,
            "no topic '" + name + "' in the bag; it has: " + bag.TopicList());
    Require(std::find(candidates.begin(), candidates.end(), name) != candidates.end(), file, option,
            "topic '" + name + "' (" + topic->type + ") is not " + what);
    return name;
  }
  Require(candidates.size() == 1, file, option,
          (candidates.empty() ? "the bag has no " + what + " topic"
                              : "several " + what + " topics: " + Join(candidates)) +
              "; give " + option + " (topics: " + bag.TopicList() + ")");
  return candidates.front();
}

std::vector<std::string> TopicsWhere(const Bag& bag,
                                     const std::function<bool(const TopicInfo&)>& keep) {
  std::vector<std::string> names;
  for (const TopicInfo& topic : bag.topics()) {
    if (keep(topic)) names.push_back(topic.name);
  }
  return names;
}

// What pass 1 learns of an Image topic.
struct ImageTopic {
  std::set<std::string> encodings;
  std::set<std::pair<uint32_t, uint32_t>> sizes;  // (width, height)
  std::vector<int64_t> stamps;                    // header stamps by message index
};

struct Pair {
  size_t rgb = 0;    // message index on the rgb topic
  size_t depth = 0;  // message index on the depth topic
};

// TUM's associate.py: every (rgb, depth) pair within max_dt, closest first, each message once;
// returned by depth stamp.
std::vector<Pair> Associate(const std::vector<int64_t>& rgb, const std::vector<int64_t>& depth,
                            int64_t max_dt_ns) {
  std::vector<std::pair<int64_t, size_t>> rgb_sorted;
  for (size_t i = 0; i < rgb.size(); ++i) rgb_sorted.emplace_back(rgb[i], i);
  std::sort(rgb_sorted.begin(), rgb_sorted.end());
  struct Candidate {
    int64_t dt;
    size_t depth, rgb;
  };
  std::vector<Candidate> candidates;
  for (size_t j = 0; j < depth.size(); ++j) {
    auto it = std::lower_bound(rgb_sorted.begin(), rgb_sorted.end(),
                               std::make_pair(depth[j] - max_dt_ns, size_t{0}));
    for (; it != rgb_sorted.end() && it->first <= depth[j] + max_dt_ns; ++it) {
      candidates.push_back({std::llabs(it->first - depth[j]), j, it->second});
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return std::tie(a.dt, a.depth, a.rgb) < std::tie(b.dt, b.depth, b.rgb);
  });
  std::vector<bool> rgb_used(rgb.size()), depth_used(depth.size());
  std::vector<Pair> pairs;
  for (const Candidate& c : candidates) {
    if (rgb_used[c.rgb] || depth_used[c.depth]) continue;
    rgb_used[c.rgb] = depth_used[c.depth] = true;
    pairs.push_back({c.rgb, c.depth});
  }
  std::sort(pairs.begin(), pairs.end(), [&](const Pair& a, const Pair& b) {
    return std::tie(depth[a.depth], a.depth) < std::tie(depth[b.depth], b.depth);
  });
  return pairs;
}

// The importer's steps, in order, sharing what each learns of the bag.
class Rosbag2Import {
 public:
  Rosbag2Import(const Rosbag2Options& options, app::StageContext& ctx)
      : options_(options), ctx_(ctx), bag_(options.bag), bag_file_(bag_.path().string()) {}

  void Run() {
    SelectMetadataTopics();
    ReadFirstPass();
    SelectImageTopics();
    MakeCamera();
    MakeFrames();
    WriteFlight();
    Record();
  }

 private:
  struct Pending {
    std::optional<ImageU8> rgb;
    std::optional<ImageU16> depth;
  };

  // Topics known from the metadata alone.
  void SelectMetadataTopics() {
    info_topic_ = ResolveTopic(
        bag_, options_.info_topic, "--info-topic",
        TopicsWhere(bag_, [](const TopicInfo& t) { return t.type == kInfoType; }), kInfoType);
    use_tf_ = !options_.tf_parent.empty();
    if (use_tf_) {
      const std::vector<std::string> tf_topics =
          TopicsWhere(bag_, [](const TopicInfo& t) { return t.type == kTfType; });
      Require(!tf_topics.empty(), bag_file_, "--tf-parent",
              "the bag has no tf2_msgs/msg/TFMessage topic; it has: " + bag_.TopicList());
    } else {
      pose_topic_ =
          ResolveTopic(bag_, options_.pose_topic, "--pose-topic",
                       TopicsWhere(bag_, [](const TopicInfo& t) { return IsPoseType(t.type); }),
                       "a pose (PoseStamped, PoseWithCovarianceStamped, Odometry)");
    }
    const std::vector<std::string> image_topics =
        TopicsWhere(bag_, [](const TopicInfo& t) { return t.type == kImageType; });
    if (!options_.rgb_topic.empty()) {
      ResolveTopic(bag_, options_.rgb_topic, "--rgb-topic", image_topics, kImageType);
    }
    if (!options_.depth_topic.empty()) {
      ResolveTopic(bag_, options_.depth_topic, "--depth-topic", image_topics, kImageType);
    }
    for (const TopicInfo& topic : bag_.topics()) {
      if ((topic.type == kImageType || topic.type == kInfoType || topic.type == kTfType ||
           IsPoseType(topic.type)) &&
          topic.serialization_format != "cdr") {
        Require(false, bag_file_, topic.name,
                "serialization_format '" + topic.serialization_format + "', expected cdr");
      }
    }
  }

  // Pass 1: image stamps and encodings, the camera info, poses or TF.
  void ReadFirstPass() {
    bag_.ForEachMessage([&](const BagMessage& m) {
      const std::string& topic = m.topic->name;
      if (m.topic->type == kImageType) {
        if (!options_.rgb_topic.empty() && !options_.depth_topic.empty() &&
            topic != options_.rgb_topic && topic != options_.depth_topic) {
          return;
        }
        const ImageMsg image = DecodeImage(m.data, SourceOf(m));
        ImageTopic& entry = images_[topic];
        entry.encodings.insert(image.encoding);
        entry.sizes.insert({image.width, image.height});
        entry.stamps.push_back(image.header.stamp_ns);
      } else if (topic == info_topic_) {
        if (!info_) {
          info_ = DecodeCameraInfo(m.data, SourceOf(m));
          info_source_ = SourceOf(m).file + ": " + SourceOf(m).field;
        }
      } else if (topic == pose_topic_) {
        const PoseMsg pose = DecodePose(m.topic->type, m.data, SourceOf(m));
        poses_.push_back({static_cast<double>(pose.header.stamp_ns) * 1e-9, pose.T_F_X});
      } else if (use_tf_ && m.topic->type == kTfType) {
        const bool is_static = topic.ends_with("tf_static");
        for (const TransformMsg& t : DecodeTfMessage(m.data, SourceOf(m))) {
          tf_.Add(t, is_static, SourceOf(m));
        }
      }
    });
  }

  // Colour and depth topics: by encoding when not given.
  void SelectImageTopics() {
    std::vector<std::string> colour, depth;
    for (const auto& [name, entry] : images_) {
      std::vector<std::string> encodings(entry.encodings.begin(), entry.encodings.end());
      described_.push_back(name + " (" + Join(encodings) + ")");
      if (entry.encodings.size() != 1) continue;
      if (IsColorEncoding(*entry.encodings.begin())) colour.push_back(name);
      if (IsDepthEncoding(*entry.encodings.begin())) depth.push_back(name);
    }
    rgb_topic_ = PickImageTopic(options_.rgb_topic, "--rgb-topic", colour, "colour",
                                "rgb8, bgr8, rgba8, bgra8, mono8");
    depth_topic_ = PickImageTopic(options_.depth_topic, "--depth-topic", depth, "depth",
                                  "16UC1, mono16, 32FC1");
    rgb_entry_ = &images_.at(rgb_topic_);
    depth_entry_ = &images_.at(depth_topic_);
  }

  std::string PickImageTopic(const std::string& given, const std::string& option,
                             const std::vector<std::string>& found, const std::string& what,
                             const std::string& expected) const {
    if (!given.empty()) {
      const auto it = images_.find(given);
      Require(it != images_.end(), bag_file_, option, "topic '" + given + "' has no messages");
      Require(std::find(found.begin(), found.end(), given) != found.end(), bag_file_, option,
              "topic '" + given + "' has encoding " +
                  Join(std::vector<std::string>(it->second.encodings.begin(),
                                                it->second.encodings.end())) +
                  "; unsupported for " + what + " (expected " + expected + ")");
      return given;
    }
    Require(found.size() == 1, bag_file_, option,
            (found.empty() ? "no " + what + " Image topic" : "several " + what + " Image topics") +
                " (expected " + expected + "); Image topics: " + Join(described_) + "; give " +
                option);
    return found.front();
  }

  // The camera: intrinsics from the first CameraInfo, size shared by both image topics.
  void MakeCamera() {
    const std::string depth_encoding = *depth_entry_->encodings.begin();
    Require(info_.has_value(), bag_file_, info_topic_, "no CameraInfo message");
    camera_ = CameraFromInfo(*info_);
    camera_.depth_scale = DepthScaleOf(depth_encoding, options_.float_depth_scale);
    camera_.min_range = options_.min_range;
    camera_.max_range = options_.max_range;
    camera_.Check(info_source_);
    const std::pair<uint32_t, uint32_t> size{info_->width, info_->height};
    for (const std::string* name : {&rgb_topic_, &depth_topic_}) {
      const ImageTopic& entry = images_.at(*name);
      Require(entry.sizes.size() == 1 && *entry.sizes.begin() == size, bag_file_, *name,
              "images must all be " + std::to_string(size.first) + "x" +
                  std::to_string(size.second) + " as the CameraInfo says (registered depth)");
    }
    if (std::any_of(info_->d.begin(), info_->d.end(), [](double v) { return v != 0; })) {
      ctx_.Log("warning: " + info_topic_ + " has " + info_->distortion_model +
               " distortion; images are used as they are (pinhole)");
    }
  }

  std::optional<Transform> PoseAt(int64_t stamp_ns) const {
    if (use_tf_)
      return tf_.Lookup(options_.tf_parent, options_.tf_child, stamp_ns, options_.max_pose_gap);
    return InterpolatePose(poses_, static_cast<double>(stamp_ns) * 1e-9, options_.max_pose_gap);
  }

  // Frames: paired images with a pose at the depth stamp.
  void MakeFrames() {
    std::sort(poses_.begin(), poses_.end(),
              [](const StampedPose& a, const StampedPose& b) { return a.stamp < b.stamp; });
    if (use_tf_) {
      for (const std::string* frame : {&options_.tf_parent, &options_.tf_child}) {
        Require(tf_.HasFrame(*frame), bag_file_,
                *frame == options_.tf_parent ? "--tf-parent" : "--tf-child",
                "no TF frame '" + *frame + "'; TF has: " + tf_.Describe());
      }
    }
    pairs_ = Associate(rgb_entry_->stamps, depth_entry_->stamps,
                       static_cast<int64_t>(std::llround(options_.max_dt * 1e9)));
    for (const Pair& pair : pairs_) {
      const int64_t stamp = depth_entry_->stamps[pair.depth];
      const std::optional<Transform> T_W_C = PoseAt(stamp);
      if (!T_W_C) {
        ++without_pose_;
        continue;
      }
      io::FlightFrame frame;
      frame.timestamp = FormatStamp(stamp);
      frame.time = std::stod(frame.timestamp);
      // Listings need strictly increasing stamps: a repeated depth stamp keeps its first frame.
      if (!frames_.empty() && frame.time <= frames_.back().time) {
        ++repeated_;
        continue;
      }
      frame.T_W_C = *T_W_C;
      frame.iteration = static_cast<int>(frames_.size());
      rgb_frame_[pair.rgb] = frames_.size();
      depth_frame_[pair.depth] = frames_.size();
      frames_.push_back(frame);
    }
    Require(!frames_.empty(), bag_file_, depth_topic_,
            std::to_string(pairs_.size()) + " rgb/depth pairs within --max-dt, " +
                std::to_string(without_pose_) + " without a pose: no frame to import" +
                (use_tf_ ? " (TF: " + tf_.Describe() + ")" : ""));
  }

  // Pass 2: decode the paired images and write frames in stamp order.
  void WriteFlight() {
    StagingDir staging(io::RunLayout(ctx_.run_dir).flight());
    io::Flight header;
    header.camera = camera_;
    io::FlightWriter writer(staging.path(), header);
    std::map<size_t, Pending> pending;
    size_t next = 0;
    bag_.ForEachMessage([&](const BagMessage& m) {
      const bool is_rgb = m.topic->name == rgb_topic_;
      if (!is_rgb && m.topic->name != depth_topic_) return;
      const auto& index = is_rgb ? rgb_frame_ : depth_frame_;
      const auto it = index.find(m.index);
      if (it == index.end()) return;
      const ImageMsg image = DecodeImage(m.data, SourceOf(m));
      if (is_rgb) {
        pending[it->second].rgb = ToRgb(image, SourceOf(m));
      } else {
        pending[it->second].depth = ToDepth(image, options_.float_depth_scale, SourceOf(m));
      }
      for (auto ready = pending.find(next);
           ready != pending.end() && ready->second.rgb && ready->second.depth;
           ready = pending.find(next)) {
        writer.AddFrame(frames_[next], *ready->second.rgb, *ready->second.depth, nullptr, nullptr);
        pending.erase(ready);
        ++next;
      }
    });
    Require(next == frames_.size(), bag_file_, rgb_topic_,
            "the bag changed between passes (" + std::to_string(next) + " of " +
                std::to_string(frames_.size()) + " frames read)");
    writer.Finish();
    staging.Commit();
  }

  void Record() {
    const fs::path flight_dir = io::RunLayout(ctx_.run_dir).flight();
    app::RecordFrames(*ctx_.db, ctx_.run->id(), io::ReadFlight(flight_dir));
    if (!bag_.metadata_file().empty()) ctx_.run->AddArtifact(db::Role::kIn, bag_.metadata_file());
    for (const fs::path& file : bag_.files()) ctx_.run->AddArtifact(db::Role::kIn, file);
    ctx_.run->AddOutputsUnder(flight_dir);
    ctx_.Log("wrote " + std::to_string(frames_.size()) + " frames to " + flight_dir.string() +
             " (" + rgb_topic_ + ": " + std::to_string(rgb_entry_->stamps.size()) + ", " +
             depth_topic_ + ": " + std::to_string(depth_entry_->stamps.size()) + " messages; " +
             std::to_string(pairs_.size()) + " pairs, " + std::to_string(without_pose_) +
             " dropped without a pose, " + std::to_string(repeated_) + " with a repeated stamp)");
  }

  const Rosbag2Options& options_;
  app::StageContext& ctx_;
  const Bag bag_;
  const std::string bag_file_;

  // Topics.
  std::string info_topic_, pose_topic_, rgb_topic_, depth_topic_;
  bool use_tf_ = false;

  // Pass 1.
  std::map<std::string, ImageTopic> images_;
  std::vector<std::string> described_;  // "<topic> (<encodings>)" of every Image topic read
  std::optional<CameraInfoMsg> info_;
  std::string info_source_;
  std::vector<StampedPose> poses_;
  TfBuffer tf_;
  const ImageTopic* rgb_entry_ = nullptr;
  const ImageTopic* depth_entry_ = nullptr;

  // Camera and frames.
  PinholeCamera camera_;
  std::vector<Pair> pairs_;
  std::vector<io::FlightFrame> frames_;
  std::map<size_t, size_t> rgb_frame_, depth_frame_;  // message index → frame index
  size_t without_pose_ = 0, repeated_ = 0;
};

}  // namespace

void ImportRosbag2(const Rosbag2Options& options, app::StageContext& ctx) {
  Rosbag2Import(options, ctx).Run();
}

}  // namespace semexp::import
