// Prints the tree type and node count of an .ot file read through OctoMap's registry, and
// whether it is a SemanticOcTree. Never constructs a tree itself.
#include <octomap/AbstractOcTree.h>

#include <cstdio>
#include <memory>

#include "pipeline/map/semantic_octree.h"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  std::unique_ptr<octomap::AbstractOcTree> tree(octomap::AbstractOcTree::read(argv[1]));
  if (!tree) return 1;
  const bool semantic = dynamic_cast<semexp::map::SemanticOcTree*>(tree.get()) != nullptr;
  std::printf("%s %zu %s\n", tree->getTreeType().c_str(), tree->size(),
              semantic ? "semantic" : "other");
  return 0;
}
