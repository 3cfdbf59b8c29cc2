#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/map/semantic_octree.h"
#include "pipeline/planner/raycast.h"
#include "pipeline/planner/view.h"
#include "pipeline/world/world.h"

namespace semexp::planner {

enum class Evaluator { kRaycast, kExhaustive };

// "raycast" | "exhaustive", for messages and test names.
const char* EvaluatorName(Evaluator evaluator);

// Either gain evaluator behind one call. With `threads` > 1 ForEachVisible spreads views over
// the threads; every set equals the one Visible gives. The calls themselves are not thread-safe.
// The tree and the box must outlive it. The raycast evaluator reads a copy of the box made at
// construction (one copy, shared by all threads): either build a Visibility per planning
// iteration and leave the tree alone while it lives, or keep one across iterations and call
// Update with the changes of every frame integrated since it was built or last updated; its sets
// then equal those of one built afresh on the tree.
class Visibility {
 public:
  Visibility(const map::SemanticOcTree& tree, const world::Aabb& bounds_W, const ViewModel& model,
             Evaluator evaluator, const RaycastOptions& raycast = {}, int threads = 1);

  // After the tree has taken `changes` (all of them: one frame's, or several frames' in order),
  // brings the raycast copy up to date (the exhaustive evaluator reads the tree itself). Not
  // concurrently with queries.
  void Update(const std::vector<map::NodeChange>& changes);

  VisibleSet Visible(const View& view) const;
  // Calls fn(i, visible set of views[i]) once per view, concurrently from up to `threads` threads
  // (fn must allow that for different i, e.g. by writing only slot i of a result).
  void ForEachVisible(const std::vector<View>& views,
                      const std::function<void(size_t, const VisibleSet&)>& fn) const;
  Evaluator evaluator() const { return evaluator_; }
  int threads() const { return threads_; }

 private:
  const map::SemanticOcTree& tree_;
  world::Aabb bounds_W_;
  ViewModel model_;
  Evaluator evaluator_;
  int threads_;
  std::unique_ptr<RaycastMap> map_;                         // kRaycast: shared by the threads
  std::vector<std::unique_ptr<RaycastEvaluator>> raycast_;  // kRaycast: one per thread
};

}  // namespace semexp::planner
