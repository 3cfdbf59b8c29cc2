#include "pipeline/map/semantic_octree.h"

#include <bitset>
#include <istream>
#include <ostream>

namespace semexp::map {
namespace {

static_assert(sizeof(SemanticOcTreeNode) == 24, "node layout grew: check the memory budget (docs/performance.md)");

template <typename T>
void Put(std::ostream& s, const T& value) {
  s.write(reinterpret_cast<const char*>(&value), sizeof(T));
}
template <typename T>
void Get(std::istream& s, T& value) {
  s.read(reinterpret_cast<char*>(&value), sizeof(T));
}

// Registers the tree type with OctoMap when the library is loaded (pattern of ColorOcTree).
struct Registrar {
  Registrar() { SemanticOcTree::EnsureRegistered(); }
};
const Registrar kRegistrar;

}  // namespace

void SemanticOcTree::EnsureRegistered() {
  static const bool registered = [] {
    auto* prototype = new SemanticOcTree(0.1);
    prototype->clearKeyRays();
    registerTreeType(prototype);
    return true;
  }();
  (void)registered;
}

SemanticOcTree::SemanticOcTree(double res)
    : octomap::OccupancyOcTreeBase<SemanticOcTreeNode>(res) {}

SemanticOcTreeNode* SemanticOcTree::SearchWithDepth(const octomap::OcTreeKey& key,
                                                    unsigned& depth) const {
  // OcTreeBaseImpl::search(key) at full depth, counting the levels descended.
  depth = 0;
  if (root == nullptr) return nullptr;
  SemanticOcTreeNode* node = root;
  for (int i = static_cast<int>(tree_depth) - 1; i >= 0; --i) {
    const unsigned pos = octomap::computeChildIdx(key, i);
    if (!nodeChildExists(node, pos)) return nodeHasChildren(node) ? nullptr : node;
    node = getNodeChild(node, pos);
    ++depth;
  }
  return node;
}

SemanticOcTree::Update SemanticOcTree::UpdateOccupancy(const octomap::OcTreeKey& key,
                                                       bool occupied) {
  // OccupancyOcTreeBase::updateNode(key, occupied) and updateNode(key, log_odds): the early abort
  // when the node search(key) finds is already clamped in the update's direction.
  const float log_odds_update = occupied ? prob_hit_log : prob_miss_log;
  Update result;
  result.node = SearchWithDepth(key, result.depth);
  if (result.node != nullptr &&
      ((log_odds_update >= 0 && result.node->getLogOdds() >= clamping_thres_max) ||
       (log_odds_update <= 0 && result.node->getLogOdds() <= clamping_thres_min))) {
    return result;
  }
  result.changed = true;
  bool created_root = false;
  if (root == nullptr) {
    root = new SemanticOcTreeNode();
    ++tree_size;
    created_root = true;
  }
  // The depth of the node returned follows from the change in node count. updateNodeRecurs
  // creates nodes (one per missing level, or 8 per level when expanding a pruned node) and each
  // pruning deletes 8 leaves, returning the pruned node one level up. A pruning needs all 8
  // children of the voxel's parent present after the update, so the parent existed with at least
  // 7 of them: at most the voxel itself was created, and no pruned node was expanded (an expanded
  // voxel's new log-odds differs from its 7 copies). Hence with p prunings the count changed by
  // -8p or 1 - 8p, and without pruning by >= 0.
  const size_t before = tree_size;
  result.node = updateNodeRecurs(root, created_root, key, 0, log_odds_update, false);
  const auto grown = static_cast<int64_t>(tree_size) - static_cast<int64_t>(before);
  result.depth = tree_depth;
  if (grown < 0) result.depth -= static_cast<unsigned>((-grown + 7) / 8);
  return result;
}

TopK& SemanticOcTree::MutableTopK(SemanticOcTreeNode& node) {
  if (node.topk == 0) {
    topk_pool_.emplace_back();
    node.topk = static_cast<uint32_t>(topk_pool_.size());
  }
  return topk_pool_[node.topk - 1];
}

const TopK* SemanticOcTree::FindTopK(const SemanticOcTreeNode& node) const {
  return node.topk == 0 ? nullptr : &topk_pool_[node.topk - 1];
}

std::ostream& SemanticOcTree::writeData(std::ostream& s) const {
  if (root != nullptr) WriteRecursive(root, s);
  return s;
}

// Fails through the stream, as OctoMap's own readData does: AbstractOcTree::read() holds the tree
// it created in a raw pointer, so an exception from here leaked the whole tree.
std::istream& SemanticOcTree::readData(std::istream& s) {
  clear();
  topk_pool_.clear();
  root = new SemanticOcTreeNode();
  // Corrupt data leaves `s` failed instead of throwing: AbstractOcTree::read, which calls this,
  // would leak the tree it created (tests/fuzz); ReadSemanticTree checks the stream.
  ReadRecursive(root, 0, s);
  if (!s) {
    clear();  // no half-read tree
    topk_pool_.clear();
    return s;
  }
  tree_size = calcNumNodes();
  return s;
}

void SemanticOcTree::WriteRecursive(const SemanticOcTreeNode* node, std::ostream& s) const {
  Put(s, node->getValue());
  Put(s, node->label);
  Put(s, node->visits);
  Put(s, node->confidence);
  const TopK* topk = FindTopK(*node);
  const uint8_t has_topk = topk != nullptr ? 1 : 0;
  Put(s, has_topk);
  if (topk != nullptr) {
    for (int i = 0; i < TopK::kSize; ++i) Put(s, topk->label[static_cast<size_t>(i)]);
    for (int i = 0; i < TopK::kSize; ++i) Put(s, topk->prob[static_cast<size_t>(i)]);
  }
  std::bitset<8> children;
  for (unsigned i = 0; i < 8; ++i) children[i] = nodeChildExists(node, i);
  const auto bits = static_cast<char>(children.to_ulong());
  s.write(&bits, 1);
  for (unsigned i = 0; i < 8; ++i) {
    if (children[i]) WriteRecursive(getNodeChild(node, i), s);
  }
}

void SemanticOcTree::ReadRecursive(SemanticOcTreeNode* node, unsigned depth, std::istream& s) {
  float value = 0;
  Get(s, value);
  node->setValue(value);
  Get(s, node->label);
  Get(s, node->visits);
  Get(s, node->confidence);
  uint8_t has_topk = 0;
  Get(s, has_topk);
  node->topk = 0;
  if (has_topk != 0) {
    TopK& topk = MutableTopK(*node);
    for (int i = 0; i < TopK::kSize; ++i) Get(s, topk.label[static_cast<size_t>(i)]);
    for (int i = 0; i < TopK::kSize; ++i) Get(s, topk.prob[static_cast<size_t>(i)]);
  }
  char bits = 0;
  s.read(&bits, 1);
  if (!s) return;
  const std::bitset<8> children(static_cast<unsigned long>(static_cast<unsigned char>(bits)));
  if (children.any() && depth >= tree_depth) {  // no key addresses a node below the leaves
    s.setstate(std::ios::failbit);
    return;
  }
  for (unsigned i = 0; i < 8; ++i) {
    if (!children[i]) continue;
    ReadRecursive(createNodeChild(node, i), depth + 1, s);
    if (!s) return;
  }
}

}  // namespace semexp::map
