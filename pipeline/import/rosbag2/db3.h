#pragma once

// rosbag2's sqlite3 storage: tables topics(id, name, type, serialization_format, ...) and
// messages(id, topic_id, timestamp, data). Opened read-only and immutable, so bags on read-only
// media work and nothing is ever written beside them.

#include <filesystem>
#include <vector>

#include "pipeline/import/rosbag2/bag.h"

namespace semexp::import::rosbag2 {

// The topics table. Throws Error(path, ...) when the file is no rosbag2 database.
std::vector<TopicInfo> ReadDb3Topics(const fs::path& path);

// Every message, ordered by timestamp (then id). Throws Error(path, ...) on corruption.
void ReadDb3(const fs::path& path, const RawMessageFn& fn);

}  // namespace semexp::import::rosbag2
