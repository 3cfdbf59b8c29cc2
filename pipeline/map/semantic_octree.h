#pragma once

#include <octomap/OcTreeNode.h>
#include <octomap/OccupancyOcTreeBase.h>

#include <array>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

namespace semexp::map {

// Top-k class distribution of a voxel (Bayesian fusion): labels are class id + 1 (0 = empty
// slot), probabilities in rank order; the mass not listed is spread over all other classes.
struct TopK {
  static constexpr int kSize = 3;
  std::array<uint8_t, kSize> label{};
  std::array<float, kSize> prob{};

  float Listed() const { return prob[0] + prob[1] + prob[2]; }
  bool operator==(const TopK&) const = default;
};

// An OctoMap occupancy node with the paper's semantic fields (§3.2.3): class (its colour follows
// from the label set), confidence and visits. 24 bytes: the 8-bit label and 16-bit visits sit in
// the base node's tail padding, so max fusion costs 1.5x a stock OcTreeNode (the memory budget of docs/performance.md).
// Bayesian fusion keeps its top-k in a pool owned by the tree; `topk` indexes it (0 = none).
class SemanticOcTreeNode : public octomap::OcTreeNode {
 public:
  SemanticOcTreeNode() = default;
  SemanticOcTreeNode(const SemanticOcTreeNode& rhs) = default;

  // Pruning merges children only when they are equal in everything, semantics included.
  bool operator==(const SemanticOcTreeNode& rhs) const {
    return value == rhs.value && label == rhs.label && visits == rhs.visits &&
           confidence == rhs.confidence && topk == rhs.topk;
  }
  void copyData(const SemanticOcTreeNode& from) {
    value = from.value;
    label = from.label;
    visits = from.visits;
    confidence = from.confidence;
    topk = from.topk;
  }
  bool IsLabelled() const { return label != 0; }

  uint8_t label = 0;     // class id + 1 of the fused class; 0 = unlabelled
  uint16_t visits = 0;   // frames in which the voxel was observed as a surface
  float confidence = 0;  // confidence of the fused class
  uint32_t topk = 0;     // 1 + index into SemanticOcTree's top-k pool; 0 = none
};

// The semantic OctoMap, registered with OctoMap as tree type "SemanticOcTree" so that
// AbstractOcTree::read() of a map.ot gives one back. Link semexp_map whole-archive so that the
// registration survives in executables that never construct the tree.
class SemanticOcTree : public octomap::OccupancyOcTreeBase<SemanticOcTreeNode> {
 public:
  explicit SemanticOcTree(double res);

  // Registers the type with OctoMap's reader (idempotent; also done at static initialisation).
  static void EnsureRegistered();

  SemanticOcTree* create() const override { return new SemanticOcTree(resolution); }
  std::string getTreeType() const override { return "SemanticOcTree"; }

  // .ot data: per node log-odds, label, visits, confidence, top-k when present; children bits.
  std::istream& readData(std::istream& s) override;
  std::ostream& writeData(std::ostream& s) const override;

  // OctoMap's search(key) (the voxel, or the pruned node that holds it; nullptr when the key is
  // unknown) that also gives the depth of the node found: 16 for the voxel, less for a pruned node.
  SemanticOcTreeNode* SearchWithDepth(const octomap::OcTreeKey& key, unsigned& depth) const;

  // What UpdateOccupancy did.
  struct Update {
    SemanticOcTreeNode* node = nullptr;  // what updateNode(key, occupied) returns
    unsigned depth = 0;    // depth of `node` (16: the voxel; less: a pruned node holding it)
    bool changed = false;  // false: updateNode's early abort (already clamped), tree untouched
  };
  // Exactly updateNode(key, occupied): the same early abort on the node search(key) finds, else
  // the same recursion (updateNodeRecurs, non-lazy); the tree ends up identical. It also says
  // whether the update descended and the depth of the node returned, without another tree walk.
  Update UpdateOccupancy(const octomap::OcTreeKey& key, bool occupied);

  // The node's top-k, created (empty) on first use.
  TopK& MutableTopK(SemanticOcTreeNode& node);
  const TopK* FindTopK(const SemanticOcTreeNode& node) const;

  // Entries in the top-k pool (entries of pruned nodes are not reclaimed: such nodes are rare).
  size_t topk_pool_size() const { return topk_pool_.size(); }

 private:
  void WriteRecursive(const SemanticOcTreeNode* node, std::ostream& s) const;
  void ReadRecursive(SemanticOcTreeNode* node, unsigned depth, std::istream& s);

  std::vector<TopK> topk_pool_;
};

}  // namespace semexp::map
