#include "pipeline/map/map_io.h"

#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>

#include <bitset>
#include <fstream>
#include <iostream>
#include <streambuf>
#include <sstream>

#include "pipeline/core/error.h"

namespace semexp::map {
namespace {

// Writes the tree's structure in OctoMap's node-stream format with per-node data from `emit`,
// so stock tree types can read it back with readData().
template <typename Emit>
void WriteStructure(const SemanticOcTree& tree, const SemanticOcTreeNode* node, std::ostream& s,
                    const Emit& emit) {
  emit(*node, s);
  std::bitset<8> children;
  for (unsigned i = 0; i < 8; ++i) children[i] = tree.nodeChildExists(node, i);
  const auto bits = static_cast<char>(children.to_ulong());
  s.write(&bits, 1);
  for (unsigned i = 0; i < 8; ++i) {
    if (children[i]) WriteStructure(tree, tree.getNodeChild(node, i), s, emit);
  }
}

// OctoMap reports progress ("Reading octree type ...", "done.") on std::cout/std::cerr; a stage's
// streams are for its own messages, so map I/O runs with them silenced.
class QuietOctomap {
 public:
  QuietOctomap() : out_(std::cout.rdbuf(&null_)), err_(std::cerr.rdbuf(&null_)) {}
  ~QuietOctomap() {
    std::cout.rdbuf(out_);
    std::cerr.rdbuf(err_);
  }
  QuietOctomap(const QuietOctomap&) = delete;
  QuietOctomap& operator=(const QuietOctomap&) = delete;

 private:
  struct NullBuffer : std::streambuf {
    int overflow(int c) override { return c; }
  } null_;
  std::streambuf* out_;
  std::streambuf* err_;
};

template <typename Target>
void CopyParameters(const SemanticOcTree& from, Target& to) {
  to.setProbHit(from.getProbHit());
  to.setProbMiss(from.getProbMiss());
  to.setClampingThresMin(from.getClampingThresMin());
  to.setClampingThresMax(from.getClampingThresMax());
  to.setOccupancyThres(from.getOccupancyThres());
}

void CheckWritten(std::ofstream& out, const fs::path& path) {
  out.flush();
  if (!out) throw Error(path.string(), "", "write failed (disk full or not writable?)");
}

}  // namespace

void WriteSemanticTree(const SemanticOcTree& tree, const fs::path& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw Error(path.string(), "", "cannot create file");
  const QuietOctomap quiet;
  tree.write(out);
  CheckWritten(out, path);
}

std::unique_ptr<SemanticOcTree> ReadSemanticTree(const fs::path& path) {
  SemanticOcTree::EnsureRegistered();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string(), "", "cannot open map (run semexp-fuse first)");
  std::unique_ptr<octomap::AbstractOcTree> tree;
  const QuietOctomap quiet;
  try {
    tree.reset(octomap::AbstractOcTree::read(in));
  } catch (const Error& e) {
    throw Error(path.string(), "data", "truncated or corrupt tree data");
  }
  if (!tree) throw Error(path.string(), "header", "not a readable OctoMap .ot file");
  auto* semantic = dynamic_cast<SemanticOcTree*>(tree.get());
  if (semantic == nullptr) {
    throw Error(path.string(), "id",
                "expected tree type SemanticOcTree, got " + tree->getTreeType());
  }
  tree.release();
  return std::unique_ptr<SemanticOcTree>(semantic);
}

void WriteOccupancyBinary(const SemanticOcTree& tree, const fs::path& path) {
  const QuietOctomap quiet;
  octomap::OcTree occupancy(tree.getResolution());
  CopyParameters(tree, occupancy);
  if (tree.getRoot() != nullptr) {
    std::stringstream stream(std::ios::in | std::ios::out | std::ios::binary);
    WriteStructure(tree, tree.getRoot(), stream, [](const SemanticOcTreeNode& n, std::ostream& s) {
      const float value = n.getValue();
      s.write(reinterpret_cast<const char*>(&value), sizeof(value));
    });
    occupancy.readData(stream);
  }
  std::ofstream out(path, std::ios::binary);
  if (!out) throw Error(path.string(), "", "cannot create file");
  occupancy.writeBinary(out);
  CheckWritten(out, path);
}

void WriteClassColorTree(const SemanticOcTree& tree, const LabelSet& labels, const fs::path& path) {
  const QuietOctomap quiet;
  octomap::ColorOcTree color(tree.getResolution());
  CopyParameters(tree, color);
  if (tree.getRoot() != nullptr) {
    std::stringstream stream(std::ios::in | std::ios::out | std::ios::binary);
    WriteStructure(tree, tree.getRoot(), stream,
                   [&labels](const SemanticOcTreeNode& n, std::ostream& s) {
                     const float value = n.getValue();
                     s.write(reinterpret_cast<const char*>(&value), sizeof(value));
                     Rgb rgb{255, 255, 255};
                     if (n.label != 0 && labels.Contains(n.label - 1))
                       rgb = labels.at(n.label - 1).color;
                     s.write(reinterpret_cast<const char*>(rgb.data()), 3);
                   });
    color.readData(stream);
  }
  std::ofstream out(path, std::ios::binary);
  if (!out) throw Error(path.string(), "", "cannot create file");
  color.write(out);
  CheckWritten(out, path);
}

}  // namespace semexp::map
