#include "pipeline/map/map_change.h"

#include <string>

#include "pipeline/core/error.h"

namespace semexp::map {
namespace {

void SetSemantics(SemanticOcTree& tree, SemanticOcTreeNode& node, const NodeChange& change) {
  node.label = change.label;
  node.visits = change.visits;
  node.confidence = change.confidence;
  // The node may share its pool entry with nodes copied from it by an expansion; writing through
  // the shared entry is what fusion did, so replay does the same.
  if (change.has_topk) tree.MutableTopK(node) = change.topk;
}

}  // namespace

// Why replay gives the integrator's tree node for node, inner nodes and top-k pool included:
// OccupancyOcTreeBase::setNodeValueRecurs (OctoMap 1.9, OccupancyOcTreeBase.hxx) is, line for
// line, updateNodeRecurs with the leaf's `updateNodeLogOdds(node, update)` replaced by
// `setLogOdds(value)`: the same child creation, the same expansion of pruned nodes (8 copies,
// copyData, top-k pool index included), the same pruneNode / updateOccupancyChildren on the way
// up, and the same node returned. An update that did not early-abort always descends, and so does
// setNodeValue (it has no early abort); the value logged is the voxel's value after the update,
// already within the clamping range, so setNodeValue's clamping leaves it as it is. Every
// comparison pruning makes therefore sees the same nodes, and the semantics are written to the
// same node after the same recursion, in the same order (so new top-k pool entries get the same
// indices).
void ApplyChanges(SemanticOcTree& tree, const std::vector<NodeChange>& changes) {
  for (size_t i = 0; i < changes.size(); ++i) {
    const NodeChange& change = changes[i];
    switch (change.kind) {
      case NodeChange::Kind::kFree:
        tree.setNodeValue(change.key, change.log_odds, false);
        break;
      case NodeChange::Kind::kOccupied: {
        SemanticOcTreeNode* node = tree.setNodeValue(change.key, change.log_odds, false);
        SetSemantics(tree, *node, change);
        break;
      }
      case NodeChange::Kind::kSemantics: {
        unsigned depth = 0;
        SemanticOcTreeNode* node = tree.SearchWithDepth(change.key, depth);
        if (node == nullptr) {
          throw Error("", "change " + std::to_string(i),
                      "semantics for a key the map does not hold (corrupt log)");
        }
        if (depth != change.depth) {
          throw Error("", "change " + std::to_string(i),
                      "semantics for a node at depth " + std::to_string(change.depth) +
                          ", the map holds the key at depth " + std::to_string(depth) +
                          " (corrupt log)");
        }
        SetSemantics(tree, *node, change);
        break;
      }
      default:
        throw Error("", "change " + std::to_string(i),
                    "unknown kind " + std::to_string(static_cast<int>(change.kind)));
    }
  }
}

}  // namespace semexp::map
