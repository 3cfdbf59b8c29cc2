#pragma once

// The map-state log, RUN/map/changes.log (schemas/map_log.md): per frame, the NodeChange list
// the integrator applied, so that the map after any frame is rebuilt exactly without ray casting.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "pipeline/map/integrator.h"
#include "pipeline/map/map_change.h"
#include "pipeline/map/semantic_octree.h"

namespace semexp::io {

namespace fs = std::filesystem;

// The log's header: what a tree needs to be configured as the integrator's was.
struct MapLogHeader {
  static constexpr uint32_t kFormatVersion = 1;

  double resolution = 0.15;
  map::Fusion fusion = map::Fusion::kMax;
  double prob_hit = 0.7;
  double prob_miss = 0.4;
  double clamp_min = 0.12;
  double clamp_max = 0.97;
  double occupancy_threshold = 0.5;
  uint16_t num_classes = 150;

  static MapLogHeader From(const map::IntegratorOptions& options);
  // Sets the tree's occupancy parameters as Integrator's constructor does.
  void Configure(map::SemanticOcTree& tree) const;
  bool operator==(const MapLogHeader&) const = default;
};

// One frame block.
struct MapLogFrame {
  uint32_t index = 0;                    // the frame's index in the flight
  std::string timestamp;                 // its timestamp as the flight spells it
  int32_t iteration = 0;                 // the planning iteration that produced it (-1: none)
  std::vector<map::NodeChange> changes;  // in the order they were applied
};

// Writes a log: the header on construction, one block per Write, the end record on Finish.
// A log without its end record (Finish never called: a crashed fuse) does not read back.
// Deterministic: the same header and frames give the same bytes. Throws Error on I/O failure.
class MapLogWriter {
 public:
  // zstd level: on a paper-house exploration level 3 packs 3-5 % tighter than 1 and 2 at the
  // same writing time (0.2-0.4 ms per frame); 6 packs ~11 % tighter still at 2-3x that time.
  static constexpr int kDefaultLevel = 3;

  MapLogWriter(const fs::path& path, const MapLogHeader& header, int level = kDefaultLevel);
  ~MapLogWriter();
  MapLogWriter(const MapLogWriter&) = delete;
  MapLogWriter& operator=(const MapLogWriter&) = delete;

  void Write(uint32_t index, std::string_view timestamp, int32_t iteration,
             const std::vector<map::NodeChange>& changes);
  void Write(const MapLogFrame& frame) {
    Write(frame.index, frame.timestamp, frame.iteration, frame.changes);
  }
  // Writes the end record and closes the file.
  void Finish();

  uint32_t frames() const { return frames_; }
  uint64_t entries() const { return entries_; }
  uint64_t raw_bytes() const { return raw_bytes_; }  // entries before compression
  uint64_t compressed_bytes() const { return compressed_bytes_; }
  uint64_t file_bytes() const { return file_bytes_; }

 private:
  struct Compressor;
  fs::path path_;
  std::ofstream out_;
  std::unique_ptr<Compressor> compressor_;
  int level_;
  bool finished_ = false;
  uint32_t frames_ = 0;
  uint64_t entries_ = 0;
  uint64_t raw_bytes_ = 0;
  uint64_t compressed_bytes_ = 0;
  uint64_t file_bytes_ = 0;
  std::string block_;  // scratch
  std::string raw_;
  std::string packed_;
};

// Reads a log frame by frame. Errors are Error(path, "header" or "frame N", what), N the block's
// position in the file (0-based): truncated file, bad magic or version, checksum mismatch, an
// entry of unknown kind, a missing end record. After an Error, Next throws it again.
class MapLogReader {
 public:
  explicit MapLogReader(const fs::path& path);  // reads and validates the header
  ~MapLogReader();
  MapLogReader(const MapLogReader&) = delete;
  MapLogReader& operator=(const MapLogReader&) = delete;

  const MapLogHeader& header() const { return header_; }
  const fs::path& path() const { return path_; }
  // Reads the next frame block into `frame`; false at the (validated) end record.
  bool Next(MapLogFrame& frame);
  uint32_t frames_read() const { return frames_; }

 private:
  struct Decompressor;
  [[noreturn]] void Fail(const std::string& field, const std::string& what);
  void ReadExactly(char* data, size_t size, const std::string& field);
  struct BlockSizes {
    uint32_t entries = 0;
    uint32_t raw_bytes = 0;
  };
  void ReadEndRecord(const std::string& field);
  BlockSizes ReadFrameBlock(const std::string& field, MapLogFrame& frame);
  void CheckEntryLayout(const std::string& field, const BlockSizes& sizes,
                        std::vector<map::NodeChange>& changes);
  void ReadColumns(const std::string& field, std::vector<map::NodeChange>& changes);

  fs::path path_;
  std::ifstream in_;
  uint64_t file_size_ = 0;
  uint64_t offset_ = 0;
  MapLogHeader header_;
  std::unique_ptr<Decompressor> decompressor_;
  uint32_t frames_ = 0;
  bool ended_ = false;
  std::string error_field_;  // set once an Error was thrown
  std::string error_what_;
  std::string block_;  // scratch
  std::string raw_;
};

// The map after each frame of a log, for consumers that need not know the format:
//   MapStates states(path);
//   while (states.Next()) { states.tree(); states.frame().iteration; states.changes(); }
// The tree starts empty, configured from the header; Next applies one frame's changes to it.
class MapStates {
 public:
  explicit MapStates(const fs::path& path);

  const MapLogHeader& header() const { return reader_.header(); }
  // Reads and applies the next frame; false after the last. Throws Error(path, "frame N", ...).
  bool Next();
  // The map after frame().
  const map::SemanticOcTree& tree() const { return tree_; }
  const MapLogFrame& frame() const { return frame_; }
  const std::vector<map::NodeChange>& changes() const { return frame_.changes; }

 private:
  MapLogReader reader_;
  map::SemanticOcTree tree_;
  MapLogFrame frame_;
};

}  // namespace semexp::io
