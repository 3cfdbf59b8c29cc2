#pragma once

// rosbag2's metadata.yaml (`rosbag2_bagfile_information`), the fields the importer needs.

#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/import/rosbag2/bag.h"

namespace semexp::import::rosbag2 {

struct BagMetadata {
  int version = 0;                               // rosbag2 metadata version (1..9 seen)
  std::string storage_identifier;                // "sqlite3" | "mcap"
  std::vector<std::string> relative_file_paths;  // storage files relative to the bag directory
  std::vector<TopicInfo> topics;                 // topics_with_message_count[].topic_metadata
  std::string compression_format;                // "" | "zstd" ...
  std::string compression_mode;                  // "" | "NONE" | "FILE" | "MESSAGE"
};

// Reads and checks `path` (a metadata.yaml); throws Error(path, field, ...). Refuses compressed
// bags: their storage files (or messages) would have to be decompressed first.
BagMetadata ReadBagMetadata(const fs::path& path);

}  // namespace semexp::import::rosbag2
