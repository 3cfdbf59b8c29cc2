#pragma once

#include <filesystem>
#include <functional>
#include <vector>

#include "pipeline/io/flight.h"
#include "pipeline/io/map_log.h"

namespace semexp::stages {

// The map states of a fused run, from its map-state log RUN/map/changes.log, walked in flight
// order: what replay, metrics and render take instead of re-fusing the clouds. Every frame of the
// log must be the flight's frame of the same index and timestamp; a missing, truncated or corrupt
// log, or one of another flight, is an Error naming the log and the frame (never a silent
// re-fuse).
class RunMapStates {
 public:
  // Called with each frame's changes after they were applied (e.g. to update a planner's copy).
  using OnFrame = std::function<void(const std::vector<map::NodeChange>&)>;

  RunMapStates(const std::filesystem::path& run_dir, const io::Flight& flight);

  const io::MapLogHeader& header() const { return states_.header(); }
  const map::SemanticOcTree& tree() const { return states_.tree(); }
  // Applies the next frames whose iteration is below `iteration`: the map a plan of that
  // iteration was made on.
  const map::SemanticOcTree& AdvanceBefore(int iteration, const OnFrame& on_frame = {});
  // Applies the next frames whose iteration is `iteration` or below: the map after it.
  const map::SemanticOcTree& AdvanceThrough(int iteration, const OnFrame& on_frame = {});
  // Every run of consecutive frames of one iteration, in flight order, with the map after it.
  void ForEachIteration(const std::function<void(int, const map::SemanticOcTree&)>& fn);
  // Throws unless every frame of the flight was applied and the log ends there.
  void RequireEnd();

 private:
  // Applies the next frames while take(their iteration) holds.
  const map::SemanticOcTree& Advance(const std::function<bool(int)>& take, const OnFrame& on_frame);

  std::filesystem::path path_;
  const io::Flight& flight_;
  io::MapStates states_;
  size_t next_ = 0;  // the flight frame to apply next
};

}  // namespace semexp::stages
