#pragma once

#include <memory>
#include <optional>
#include <string>

#include "pipeline/map/semantic_octree.h"
#include "pipeline/planner/raycast.h"
#include "pipeline/planner/view.h"
#include "pipeline/world/world.h"

namespace semexp::planner {

enum class Evaluator { kRaycast, kExhaustive };

// "raycast" | "exhaustive".
std::optional<Evaluator> ParseEvaluator(const std::string& name);
// As ParseEvaluator, throwing UsageError("--evaluator", ...).
Evaluator EvaluatorFromName(const std::string& name);
const char* EvaluatorName(Evaluator evaluator);

// Either gain evaluator behind one call, built once per planning iteration (the map and the box
// must outlive it and not change while it is used). Not thread-safe (see RaycastEvaluator).
class Visibility {
 public:
  Visibility(const map::SemanticOcTree& tree, const world::Aabb& bounds_W, const ViewModel& model,
             Evaluator evaluator, const RaycastOptions& raycast = {});

  VisibleSet Visible(const View& view) const;
  Evaluator evaluator() const { return evaluator_; }

 private:
  const map::SemanticOcTree& tree_;
  world::Aabb bounds_W_;
  ViewModel model_;
  Evaluator evaluator_;
  std::unique_ptr<RaycastEvaluator> raycast_;  // only for kRaycast
};

}  // namespace semexp::planner
