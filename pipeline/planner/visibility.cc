#include "pipeline/planner/visibility.h"

#include <algorithm>
#include <atomic>

#include "pipeline/core/error.h"
#include "pipeline/core/parallel.h"
#include "pipeline/planner/exhaustive.h"

namespace semexp::planner {

const char* EvaluatorName(Evaluator evaluator) {
  return evaluator == Evaluator::kRaycast ? "raycast" : "exhaustive";
}

Visibility::Visibility(const map::SemanticOcTree& tree, const world::Aabb& bounds_W,
                       const ViewModel& model, Evaluator evaluator, const RaycastOptions& raycast,
                       int threads)
    : tree_(tree),
      bounds_W_(bounds_W),
      model_(model),
      evaluator_(evaluator),
      threads_(std::max(1, threads)) {
  model.Check();
  if (evaluator == Evaluator::kRaycast) {
    // One copy of the map; each thread's evaluator has its own ray grids and scratch.
    map_ = std::make_unique<RaycastMap>(tree, bounds_W);
    for (int t = 0; t < threads_; ++t) {
      raycast_.push_back(std::make_unique<RaycastEvaluator>(*map_, model, raycast));
    }
  }
}

void Visibility::Update(const std::vector<map::NodeChange>& changes) {
  if (map_) map_->Update(tree_, changes);
}

VisibleSet Visibility::Visible(const View& view) const {
  if (!raycast_.empty()) return raycast_.front()->Visible(view);
  return VisibleExhaustive(tree_, bounds_W_, model_, view);
}

void Visibility::ForEachVisible(const std::vector<View>& views,
                                const std::function<void(size_t, const VisibleSet&)>& fn) const {
  const int n = std::min(threads_, static_cast<int>(views.size()));
  std::atomic<size_t> next{0};  // views are taken in turn: which thread does one changes nothing
  RunInParallel(n, [&](int t) {
    VisibleSet visible;
    for (size_t i = next++; i < views.size(); i = next++) {
      if (raycast_.empty()) {
        visible = VisibleExhaustive(tree_, bounds_W_, model_, views[i]);
      } else {
        raycast_[static_cast<size_t>(t)]->Visible(views[i], visible);
      }
      fn(i, visible);
    }
  });
}

}  // namespace semexp::planner
