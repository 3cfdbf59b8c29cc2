#include "pipeline/stages/run_map_states.h"

#include <string>

#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"
#include "pipeline/io/run_layout.h"

namespace semexp::stages {
namespace {

fs::path ExistingLog(const fs::path& run_dir) {
  const fs::path path = io::RunLayout(run_dir).map().changes_log();
  Require(fs::is_regular_file(path), path.string(), "",
          "not found (run semexp-fuse first: later stages read their map states from it)");
  return path;
}

}  // namespace

RunMapStates::RunMapStates(const fs::path& run_dir, const io::Flight& flight)
    : path_(ExistingLog(run_dir)), flight_(flight), states_(path_) {}

const map::SemanticOcTree& RunMapStates::Advance(const std::function<bool(int)>& take,
                                                 const OnFrame& on_frame) {
  while (next_ < flight_.frames.size() && take(flight_.frames[next_].iteration)) {
    const io::FlightFrame& frame = flight_.frames[next_];
    const std::string where = "frame " + std::to_string(next_);
    Require(states_.Next(), path_.string(), where,
            "the log ends before the flight's frame " + frame.timestamp +
                " (fused from another flight: rerun semexp-fuse)");
    Require(states_.frame().index == next_ && states_.frame().timestamp == frame.timestamp,
            path_.string(), where,
            "is frame " + states_.frame().timestamp + ", the flight's is " + frame.timestamp +
                " (fused from another flight: rerun semexp-fuse)");
    if (on_frame) on_frame(states_.changes());
    ++next_;
  }
  return states_.tree();
}

const map::SemanticOcTree& RunMapStates::AdvanceBefore(int iteration, const OnFrame& on_frame) {
  return Advance([iteration](int i) { return i < iteration; }, on_frame);
}

const map::SemanticOcTree& RunMapStates::AdvanceThrough(int iteration, const OnFrame& on_frame) {
  return Advance([iteration](int i) { return i <= iteration; }, on_frame);
}

void RunMapStates::ForEachIteration(
    const std::function<void(int, const map::SemanticOcTree&)>& fn) {
  while (next_ < flight_.frames.size()) {
    // A run of consecutive frames of one iteration (flights need not be sorted by iteration).
    const int iteration = flight_.frames[next_].iteration;
    fn(iteration, Advance([iteration](int i) { return i == iteration; }, {}));
  }
}

void RunMapStates::RequireEnd() {
  Require(next_ == flight_.frames.size(), path_.string(), "frame " + std::to_string(next_),
          "not every frame of the flight was read");
  Require(!states_.Next(), path_.string(), "frame " + std::to_string(next_),
          "the log has more frames than the flight (fused from another flight: rerun "
          "semexp-fuse)");
}

}  // namespace semexp::stages
