#include "pipeline/import/rosbag2/bag.h"

#include <map>

#include "pipeline/core/error.h"
#include "pipeline/import/rosbag2/db3.h"
#include "pipeline/import/rosbag2/mcap.h"
#include "pipeline/import/rosbag2/metadata.h"

namespace semexp::import::rosbag2 {

namespace {

std::string StorageOf(const fs::path& file) {
  if (file.extension() == ".db3") return "sqlite3";
  if (file.extension() == ".mcap") return "mcap";
  throw Error(file.string(), "file", "expected a bag directory (metadata.yaml), a .db3 or a .mcap");
}

}  // namespace

Bag::Bag(const fs::path& path) : path_(path) {
  if (fs::is_directory(path)) {
    metadata_ = path / "metadata.yaml";
    Require(fs::is_regular_file(metadata_), metadata_.string(), "file",
            "no metadata.yaml in the bag directory");
    const BagMetadata meta = ReadBagMetadata(metadata_);
    storage_ = meta.storage_identifier;
    for (const std::string& rel : meta.relative_file_paths) {
      const fs::path file = path / rel;
      Require(fs::is_regular_file(file), metadata_.string(), "relative_file_paths",
              "storage file " + file.string() + " does not exist");
      files_.push_back(file);
    }
    topics_ = meta.topics;
  } else {
    Require(fs::is_regular_file(path), path.string(), "BAG", "no such bag directory or file");
    storage_ = StorageOf(path);
    files_.push_back(path);
  }
  if (topics_.empty()) {
    // No metadata (or an old one without topics): ask the storage.
    for (const fs::path& file : files_) {
      const auto found = storage_ == "sqlite3" ? ReadDb3Topics(file) : ReadMcapTopics(file);
      for (const TopicInfo& topic : found) {
        if (!FindTopic(topic.name)) topics_.push_back(topic);
      }
    }
  }
}

const TopicInfo* Bag::FindTopic(const std::string& name) const {
  for (const TopicInfo& topic : topics_) {
    if (topic.name == name) return &topic;
  }
  return nullptr;
}

std::string Bag::TopicList() const {
  if (topics_.empty()) return "(none)";
  std::string list;
  for (const TopicInfo& topic : topics_) {
    if (!list.empty()) list += ", ";
    list += topic.name + " (" + topic.type + ")";
  }
  return list;
}

void Bag::ForEachMessage(const MessageFn& fn) const {
  std::map<std::string, size_t> counts;  // per-topic message index
  for (const fs::path& file : files_) {
    const RawMessageFn raw = [&](const TopicInfo& topic, int64_t log_time_ns,
                                 std::span<const uint8_t> data) {
      // Hand out the bag's own TopicInfo (stable address); storage-only topics use the storage's.
      const TopicInfo* known = FindTopic(topic.name);
      BagMessage message;
      message.topic = known ? known : &topic;
      message.log_time_ns = log_time_ns;
      message.data = data;
      message.index = counts[topic.name]++;
      message.file = &file;
      fn(message);
    };
    if (storage_ == "sqlite3") {
      ReadDb3(file, raw);
    } else {
      ReadMcap(file, raw);
    }
  }
}

}  // namespace semexp::import::rosbag2
