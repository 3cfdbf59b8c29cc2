#include "pipeline/import/rosbag2/metadata.h"

#include <yaml-cpp/yaml.h>

#include "pipeline/core/error.h"

namespace semexp::import::rosbag2 {

namespace {

std::string Text(const YAML::Node& node, const std::string& file, const std::string& field) {
  if (!node) return "";
  if (!node.IsScalar()) throw Error(file, field, "expected a string");
  return node.as<std::string>();
}

// The fields of a parsed metadata.yaml.
BagMetadata ReadFields(const YAML::Node& root, const std::string& file) {
  Require(root.IsMap(), file, "rosbag2_bagfile_information",
          "missing; not a rosbag2 metadata.yaml");
  const YAML::Node info = root["rosbag2_bagfile_information"];
  Require(info && info.IsMap(), file, "rosbag2_bagfile_information",
          "missing; not a rosbag2 metadata.yaml");
  BagMetadata meta;
  try {
    meta.version = info["version"] ? info["version"].as<int>() : 0;
  } catch (const YAML::Exception&) {
    throw Error(file, "version", "expected an integer");
  }
  meta.storage_identifier = Text(info["storage_identifier"], file, "storage_identifier");
  Require(meta.storage_identifier == "sqlite3" || meta.storage_identifier == "mcap", file,
          "storage_identifier", "expected sqlite3 or mcap, got '" + meta.storage_identifier + "'");
  meta.compression_format = Text(info["compression_format"], file, "compression_format");
  meta.compression_mode = Text(info["compression_mode"], file, "compression_mode");
  if (!meta.compression_mode.empty() && meta.compression_mode != "NONE") {
    throw Error(file, "compression_mode",
                "compressed bags (" + meta.compression_mode + ", " + meta.compression_format +
                    ") are not supported; decompress first (ros2 bag decompress, or ros2 bag "
                    "convert without compression)");
  }
  if (const YAML::Node paths = info["relative_file_paths"]; paths && paths.IsSequence()) {
    for (size_t i = 0; i < paths.size(); ++i) {
      meta.relative_file_paths.push_back(
          Text(paths[i], file, "relative_file_paths[" + std::to_string(i) + "]"));
    }
  } else if (const YAML::Node files = info["files"]; files && files.IsSequence()) {
    for (size_t i = 0; i < files.size(); ++i) {
      const std::string field = "files[" + std::to_string(i) + "]";
      Require(files[i].IsMap(), file, field, "expected a mapping with 'path'");
      meta.relative_file_paths.push_back(Text(files[i]["path"], file, field + ".path"));
    }
  }
  Require(!meta.relative_file_paths.empty(), file, "relative_file_paths",
          "expected at least one storage file");
  if (const YAML::Node topics = info["topics_with_message_count"]; topics) {
    Require(topics.IsSequence(), file, "topics_with_message_count", "expected a list");
    for (size_t i = 0; i < topics.size(); ++i) {
      const std::string field = "topics_with_message_count[" + std::to_string(i) + "]";
      Require(topics[i].IsMap(), file, field, "expected a mapping with 'topic_metadata'");
      const YAML::Node tm = topics[i]["topic_metadata"];
      Require(tm && tm.IsMap(), file, field + ".topic_metadata", "missing");
      TopicInfo topic;
      topic.name = Text(tm["name"], file, field + ".topic_metadata.name");
      topic.type = Text(tm["type"], file, field + ".topic_metadata.type");
      topic.serialization_format =
          Text(tm["serialization_format"], file, field + ".topic_metadata.serialization_format");
      Require(!topic.name.empty(), file, field + ".topic_metadata.name", "empty");
      meta.topics.push_back(std::move(topic));
    }
  }
  return meta;
}

}  // namespace

BagMetadata ReadBagMetadata(const fs::path& path) {
  const std::string file = path.string();
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw Error(file, "yaml", std::string("cannot parse: ") + e.what());
  }
  // yaml-cpp throws on operator[] of a scalar: every node subscripted is checked to be a
  // mapping first, and anything else it throws still becomes an Error (tests/fuzz).
  try {
    return ReadFields(root, file);
  } catch (const YAML::Exception& e) {
    throw Error(file, "yaml", std::string("unexpected structure: ") + e.what());
  }
}

}  // namespace semexp::import::rosbag2
