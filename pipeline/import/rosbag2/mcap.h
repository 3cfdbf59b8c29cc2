#pragma once

// MCAP storage (https://mcap.dev/spec), read linearly through the data section: no summary
// needed, so files cut short by a crash still read up to the damage (which is then an Error).

#include <filesystem>
#include <vector>

#include "pipeline/import/rosbag2/bag.h"

namespace semexp::import::rosbag2 {

// Every message of `path` in file order (chunks decompressed: none, lz4, zstd; sizes and
// non-zero CRCs checked). The topic's type is its schema's name. Throws Error(path, ...).
void ReadMcap(const fs::path& path, const RawMessageFn& fn);

// The channels of `path` as topics, in order of first appearance (a full linear read).
std::vector<TopicInfo> ReadMcapTopics(const fs::path& path);

}  // namespace semexp::import::rosbag2
