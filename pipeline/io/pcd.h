#pragma once

// Annotated clouds as PCD files (schemas/cloud.md): what semexp-annotate writes to
// RUN/clouds/<ts>.pcd and semexp-fuse reads.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/cloud/cloud.h"
#include "pipeline/core/labels.h"

namespace semexp::io {

namespace fs = std::filesystem;
// How a PCD stores its points (its DATA line). binary_compressed is PCL's: the points field by
// field (all x, then all y, ...), LZF-compressed; a full frame shrinks ~3x.
enum class PcdData { kBinary, kBinaryCompressed };

// Writes PCDs (fields x y z rgb label confidence [label_2 confidence_2 label_3 confidence_3],
// VIEWPOINT = T_W_C, DATA `data`) atomically. `rgb` is the class colour from `labels`, white for
// label 0. Same cloud → same bytes, whatever was written before. Throws Error naming the file
// (e.g. a label not in `labels`). Keeps its buffers from one cloud to the next (a compressed
// frame needs ~25 MB); `labels` must outlive it.
class CloudWriter {
 public:
  CloudWriter(const LabelSet& labels, PcdData data);
  void Write(const fs::path& path, const cloud::AnnotatedCloud& cloud);

 private:
  const LabelSet& labels_;
  PcdData data_;
  std::vector<uint32_t> colors_;   // packed rgb by label
  std::vector<uint32_t> columns_;  // binary_compressed: the field values, field by field
  std::vector<char> packed_;       // binary_compressed: the two sizes, then the LZF bytes
};

// One cloud with a CloudWriter of its own.
void WriteCloud(const fs::path& path, const cloud::AnnotatedCloud& cloud, const LabelSet& labels,
                PcdData data = PcdData::kBinaryCompressed);

// Reads a PCD written by WriteCloud, or any binary or binary_compressed PCD with those fields (in
// any order; extra fields and bytes after the last point, which PCL's writer adds, are ignored).
// Checks fields (names, types, sizes, counts), VIEWPOINT (required), sizes and truncation (and
// the LZF data), finite coordinates and confidences in 0..1. Throws Error(path, field, ...), e.g.
// "clouds/0.2.pcd: fields: missing 'confidence'".
cloud::AnnotatedCloud ReadCloud(const fs::path& path);
// The same into `cloud`, reusing its memory: for loops over many frames (fresh memory for 300k
// points costs more than reading them). On error `cloud` holds no meaningful points.
void ReadCloud(const fs::path& path, cloud::AnnotatedCloud& cloud);

// RUN/clouds/<timestamp>.pcd
fs::path CloudPath(const fs::path& run_dir, const std::string& timestamp);

}  // namespace semexp::io
