#pragma once

#include <filesystem>
#include <memory>

#include "pipeline/core/labels.h"
#include "pipeline/map/semantic_octree.h"

namespace semexp::io {

namespace fs = std::filesystem;

// map.ot: the semantic tree in OctoMap's .ot container (tree type "map::SemanticOcTree").
void WriteSemanticTree(const map::SemanticOcTree& tree, const fs::path& path);
// Reads a map.ot; throws Error naming the file when it is missing, truncated or of another type.
std::unique_ptr<map::SemanticOcTree> ReadSemanticTree(const fs::path& path);

// map.bt: occupancy only, OctoMap's binary format, readable by every OctoMap tool.
void WriteOccupancyBinary(const map::SemanticOcTree& tree, const fs::path& path);

// map_color.ot: a ColorOcTree with the same structure and occupancy, each voxel in its class
// colour (unlabelled: white), for octovis.
void WriteClassColorTree(const map::SemanticOcTree& tree, const LabelSet& labels, const fs::path& path);

}  // namespace semexp::io
