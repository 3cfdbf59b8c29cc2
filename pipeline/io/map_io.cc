#include "pipeline/io/map_io.h"

#include <fcntl.h>
#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>
#include <unistd.h>

#include <cstdio>

#include <bitset>
#include <fstream>
#include <iostream>
#include <sstream>
#include <streambuf>

#include "pipeline/core/error.h"

namespace semexp::io {

using map::SemanticOcTree;
using map::SemanticOcTreeNode;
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

// OctoMap reports progress ("Reading octree type ...", "done.") on std::cout/std::cerr and, from
// its compiled library, with fprintf(stderr); a stage's streams are for its own messages, so map
// I/O runs with all of them silenced (stages are single-threaded around map I/O).
class QuietOctomap {
 public:
  QuietOctomap() : out_(std::cout.rdbuf(&null_)), err_(std::cerr.rdbuf(&null_)) {
    std::fflush(stderr);
    saved_fd_ = ::dup(STDERR_FILENO);
    const int null_fd = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (saved_fd_ >= 0 && null_fd >= 0) ::dup2(null_fd, STDERR_FILENO);
    if (null_fd >= 0) ::close(null_fd);
  }
  ~QuietOctomap() {
    std::fflush(stderr);
    if (saved_fd_ >= 0) {
      ::dup2(saved_fd_, STDERR_FILENO);
      ::close(saved_fd_);
    }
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
  int saved_fd_ = -1;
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
  const QuietOctomap quiet;
  std::unique_ptr<octomap::AbstractOcTree> tree(octomap::AbstractOcTree::read(in));
  if (!tree) throw Error(path.string(), "header", "not a readable OctoMap .ot file");
  auto* semantic = dynamic_cast<SemanticOcTree*>(tree.get());
  if (semantic == nullptr) {
    throw Error(path.string(), "id",
                "expected tree type SemanticOcTree, got " + tree->getTreeType());
  }
  // readData leaves the stream failed on truncated data or a node below depth 16.
  if (!in) throw Error(path.string(), "data", "truncated or corrupt tree data");
  // fuse's --resolution range: outside it OctoMap's coordinate → key casts overflow (UB).
  const double res = tree->getResolution();
  if (!(res >= 0.001 && res <= 10)) {
    throw Error(path.string(), "res", "expected 0.001..10 m, got " + std::to_string(res));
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

}  // namespace semexp::io
