#pragma once

// A ROS 2 bag read without ROS: metadata.yaml plus .db3 (SQLite) or .mcap storage files, messages
// handed out as serialized bytes in storage order.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace semexp::import::rosbag2 {

namespace fs = std::filesystem;

// One topic as the bag declares it.
struct TopicInfo {
  std::string name;                  // e.g. "/camera/color/image_raw"
  std::string type;                  // e.g. "sensor_msgs/msg/Image"
  std::string serialization_format;  // "cdr" for every bag we read
};

// A message as a storage file holds it. `data` is valid only during the callback.
using RawMessageFn =
    std::function<void(const TopicInfo& topic, int64_t log_time_ns, std::span<const uint8_t> data)>;

// A message of a bag, with where it came from (for errors that name file, topic and index).
struct BagMessage {
  const TopicInfo* topic = nullptr;
  int64_t log_time_ns = 0;         // when the recorder received it (not the header stamp)
  std::span<const uint8_t> data;   // serialized message (CDR); valid only during the callback
  size_t index = 0;                // 0-based index among this topic's messages
  const fs::path* file = nullptr;  // the storage file
};

using MessageFn = std::function<void(const BagMessage& message)>;

class Bag {
 public:
  // `path` is a bag directory (metadata.yaml + storage files) or a single .db3 / .mcap file.
  // Throws Error naming the file for anything unreadable or unsupported (file compression).
  explicit Bag(const fs::path& path);

  const fs::path& path() const { return path_; }
  const std::vector<fs::path>& files() const { return files_; }  // storage files, in order
  const fs::path& metadata_file() const { return metadata_; }    // empty for a single file
  const std::vector<TopicInfo>& topics() const { return topics_; }
  const TopicInfo* FindTopic(const std::string& name) const;
  // "name (type), ..." for error messages.
  std::string TopicList() const;

  // Every message of every storage file, in storage order (db3: by receive time).
  void ForEachMessage(const MessageFn& fn) const;

 private:
  fs::path path_;
  fs::path metadata_;
  std::string storage_;  // "sqlite3" | "mcap"
  std::vector<fs::path> files_;
  std::vector<TopicInfo> topics_;
};

}  // namespace semexp::import::rosbag2
