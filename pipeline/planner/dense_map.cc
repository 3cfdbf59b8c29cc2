#include "pipeline/planner/dense_map.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "pipeline/core/error.h"

namespace semexp::planner {

KeyBox BoundsKeys(const map::SemanticOcTree& tree, const world::Aabb& bounds_W) {
  KeyBox box;
  box.empty = false;
  for (int a = 0; a < 3; ++a) {
    octomap::key_type lo = 0;
    octomap::key_type hi = 0;
    if (!tree.coordToKeyChecked(bounds_W.min[a], lo) ||
        !tree.coordToKeyChecked(bounds_W.max[a], hi)) {
      throw Error("", "bounds", "exploration box leaves the map's key range");
    }
    // The voxel holding a face may have its centre outside the box: step inwards.
    int first = lo;
    int last = hi;
    if (tree.keyToCoord(lo) < bounds_W.min[a]) ++first;
    if (tree.keyToCoord(hi) > bounds_W.max[a]) --last;
    if (first > last) {
      box.empty = true;
      first = last = lo;
    }
    box.min[a] = static_cast<octomap::key_type>(first);
    box.max[a] = static_cast<octomap::key_type>(last);
  }
  return box;
}

KeyBox Grow(const KeyBox& box, int margin) {
  KeyBox grown = box;
  if (box.empty) return grown;
  for (int a = 0; a < 3; ++a) {
    grown.min[a] = static_cast<octomap::key_type>(std::max(0, box.min[a] - margin));
    grown.max[a] = static_cast<octomap::key_type>(std::min(65535, box.max[a] + margin));
  }
  return grown;
}

KeyBox Intersect(const KeyBox& a, const KeyBox& b) {
  KeyBox out{octomap::OcTreeKey(0, 0, 0), octomap::OcTreeKey(0, 0, 0), true};
  if (a.empty || b.empty) return out;
  for (int i = 0; i < 3; ++i) {
    out.min[i] = std::max(a.min[i], b.min[i]);
    out.max[i] = std::min(a.max[i], b.max[i]);
    if (out.min[i] > out.max[i]) return out;
  }
  out.empty = false;
  return out;
}

KeyBox NodeKeys(const octomap::OcTreeKey& key, unsigned depth) {
  KeyBox box{key, key, false};
  const unsigned below = 16 - std::min(depth, 16U);
  const unsigned mask = (1U << below) - 1;  // the key bits below the node
  for (int a = 0; a < 3; ++a) {
    box.min[a] = static_cast<octomap::key_type>(key[a] & ~mask);
    box.max[a] = static_cast<octomap::key_type>(key[a] | mask);
  }
  return box;
}

namespace {

DenseMap::Cell CellOf(const map::SemanticOcTree& tree, const map::SemanticOcTreeNode* node) {
  VisibleVoxel voxel;
  ReadVoxel(tree, node, voxel);
  return {voxel.p_occ, voxel.confidence, voxel.visits, voxel.label, voxel.state};
}

}  // namespace

DenseMap::DenseMap(const map::SemanticOcTree& tree, const KeyBox& box) : box_(box) {
  if (box.empty) return;
  for (int a = 0; a < 3; ++a) dims_[a] = box.max[a] - box.min[a] + 1;
  cells_.assign(static_cast<size_t>(dims_[0]) * dims_[1] * dims_[2], Cell{});
  const unsigned depth = tree.getTreeDepth();
  for (auto it = tree.begin_leafs_bbx(box.min, box.max), end = tree.end_leafs_bbx(); it != end;
       ++it) {
    VisibleVoxel voxel;
    ReadVoxel(tree, &*it, voxel);
    const Cell cell{voxel.p_occ, voxel.confidence, voxel.visits, voxel.label, voxel.state};
    // A leaf above the finest depth (pruned) covers 2^(depth - its depth) keys per axis.
    const int span = 1 << (depth - it.getDepth());
    const octomap::OcTreeKey corner = it.getIndexKey();
    int lo[3];
    int hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max<int>(corner[a], box.min[a]);
      hi[a] = std::min<int>(corner[a] + span - 1, box.max[a]);
    }
    for (int x = lo[0]; x <= hi[0]; ++x) {
      for (int y = lo[1]; y <= hi[1]; ++y) {
        const size_t row =
            (static_cast<size_t>(x - box.min[0]) * dims_[1] + (y - box.min[1])) * dims_[2];
        for (int z = lo[2]; z <= hi[2]; ++z) cells_[row + (z - box.min[2])] = cell;
      }
    }
  }
}

namespace {

// The nodes from the root down to the last key looked up, so that the next lookup, which in a
// frame's change list usually shares most of its path, descends only from where the keys part.
struct TreePath {
  const map::SemanticOcTreeNode* node[17] = {};  // node[d]: depth d (nullptr: unknown)
  octomap::OcTreeKey key{0, 0, 0};
  int valid = -1;  // node[0 .. valid] hold the path of `key`

  // The node of depth `depth` holding `key`, or the leaf (or unknown) above it; `found` is its
  // depth. Descends as OctoMap's search does.
  const map::SemanticOcTreeNode* Find(const map::SemanticOcTree& tree,
                                      const octomap::OcTreeKey& k, unsigned depth,
                                      unsigned& found) {
    if (valid < 0) {
      node[0] = tree.getRoot();
      valid = 0;
    }
    // Nodes of depth d are shared by keys that agree in their top d bits.
    const unsigned diff = static_cast<unsigned>((k[0] ^ key[0]) | (k[1] ^ key[1]) | (k[2] ^ key[2]));
    const int common = 16 - std::bit_width(diff);
    unsigned d = static_cast<unsigned>(std::min(common, valid));
    const map::SemanticOcTreeNode* n = node[d];
    while (d < depth && n != nullptr && tree.nodeHasChildren(n)) {
      const unsigned pos = octomap::computeChildIdx(k, static_cast<int>(15 - d));
      n = tree.nodeChildExists(n, pos) ? tree.getNodeChild(n, pos) : nullptr;
      node[++d] = n;
    }
    key = k;
    valid = static_cast<int>(d);
    found = d;
    return n;
  }
};

}  // namespace

void DenseMap::Update(const map::SemanticOcTree& tree,
                      const std::vector<map::NodeChange>& changes, std::vector<KeyBox>* refreshed) {
  if (box_.empty) return;
  TreePath path;
  for (const map::NodeChange& change : changes) {
    const unsigned depth = std::min<unsigned>(change.depth, 16);
    const KeyBox keys = Intersect(NodeKeys(change.key, depth), box_);
    if (keys.empty) continue;
    unsigned found = 0;
    const map::SemanticOcTreeNode* node = path.Find(tree, change.key, depth, found);
    if (node == nullptr || !tree.nodeHasChildren(node)) {
      Set(keys, CellOf(tree, node));  // one state for the whole node (or the leaf above it)
    } else {  // the node has been expanded since: its voxels may differ
      const KeyBox cube = NodeKeys(change.key, found);
      const int corner[3] = {cube.min[0], cube.min[1], cube.min[2]};
      Fill(tree, node, found, corner, keys);
    }
    if (refreshed != nullptr) refreshed->push_back(keys);
  }
}

// Descends as OctoMap's search does, into the children whose keys meet `keys`: a missing child of
// an inner node is unknown, a node without children a leaf (pruned above the finest depth).
void DenseMap::Fill(const map::SemanticOcTree& tree, const map::SemanticOcTreeNode* node,
                    unsigned depth, const int corner[3], const KeyBox& keys) {
  if (node == nullptr || !tree.nodeHasChildren(node) || depth == tree.getTreeDepth()) {
    Set(keys, CellOf(tree, node));
    return;
  }
  const int half = 1 << (tree.getTreeDepth() - depth - 1);
  for (unsigned pos = 0; pos < 8; ++pos) {
    // OctoMap's child index: bit 0 is key[0], bit 1 key[1], bit 2 key[2].
    const int child[3] = {corner[0] + ((pos & 1U) != 0 ? half : 0),
                          corner[1] + ((pos & 2U) != 0 ? half : 0),
                          corner[2] + ((pos & 4U) != 0 ? half : 0)};
    KeyBox sub{keys.min, keys.max, false};
    bool meets = true;
    for (int a = 0; a < 3 && meets; ++a) {
      const int lo = std::max<int>(child[a], keys.min[a]);
      const int hi = std::min<int>(child[a] + half - 1, keys.max[a]);
      meets = lo <= hi;
      sub.min[a] = static_cast<octomap::key_type>(lo);
      sub.max[a] = static_cast<octomap::key_type>(hi);
    }
    if (!meets) continue;
    Fill(tree, tree.nodeChildExists(node, pos) ? tree.getNodeChild(node, pos) : nullptr, depth + 1,
         child, sub);
  }
}

void DenseMap::Set(const KeyBox& keys, const Cell& cell) {
  for (int x = keys.min[0]; x <= keys.max[0]; ++x) {
    for (int y = keys.min[1]; y <= keys.max[1]; ++y) {
      const size_t row =
          (static_cast<size_t>(x - box_.min[0]) * dims_[1] + (y - box_.min[1])) * dims_[2];
      std::fill(cells_.begin() + static_cast<ptrdiff_t>(row + (keys.min[2] - box_.min[2])),
                cells_.begin() + static_cast<ptrdiff_t>(row + (keys.max[2] - box_.min[2]) + 1),
                cell);
    }
  }
}

octomap::OcTreeKey DenseMap::KeyOf(size_t index) const {
  const auto z = static_cast<int>(index % dims_[2]);
  index /= dims_[2];
  const auto y = static_cast<int>(index % dims_[1]);
  const auto x = static_cast<int>(index / dims_[1]);
  return octomap::OcTreeKey(static_cast<octomap::key_type>(box_.min[0] + x),
                            static_cast<octomap::key_type>(box_.min[1] + y),
                            static_cast<octomap::key_type>(box_.min[2] + z));
}

}  // namespace semexp::planner
