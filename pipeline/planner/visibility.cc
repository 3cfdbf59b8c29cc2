#include "pipeline/planner/visibility.h"

#include "pipeline/core/error.h"
#include "pipeline/planner/exhaustive.h"

namespace semexp::planner {

std::optional<Evaluator> ParseEvaluator(const std::string& name) {
  if (name == "raycast") return Evaluator::kRaycast;
  if (name == "exhaustive") return Evaluator::kExhaustive;
  return std::nullopt;
}

Evaluator EvaluatorFromName(const std::string& name) {
  const std::optional<Evaluator> evaluator = ParseEvaluator(name);
  if (!evaluator) {
    throw UsageError("--evaluator",
                     "unknown evaluator '" + name + "'; expected raycast or exhaustive");
  }
  return *evaluator;
}

const char* EvaluatorName(Evaluator evaluator) {
  return evaluator == Evaluator::kRaycast ? "raycast" : "exhaustive";
}

Visibility::Visibility(const map::SemanticOcTree& tree, const world::Aabb& bounds_W,
                       const ViewModel& model, Evaluator evaluator, const RaycastOptions& raycast)
    : tree_(tree), bounds_W_(bounds_W), model_(model), evaluator_(evaluator) {
  model.Check();
  if (evaluator == Evaluator::kRaycast) {
    raycast_ = std::make_unique<RaycastEvaluator>(tree, bounds_W, model, raycast);
  }
}

VisibleSet Visibility::Visible(const View& view) const {
  if (raycast_) return raycast_->Visible(view);
  return VisibleExhaustive(tree_, bounds_W_, model_, view);
}

}  // namespace semexp::planner
