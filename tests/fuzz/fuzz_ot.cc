// map.ot (schemas/map.md): io::ReadSemanticTree through OctoMap's AbstractOcTree::read, then
// a walk over the leaves and a point query as the consumers (metrics, render, audit) do.
#include "pipeline/io/map_io.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = semexp::fuzz::WriteInput("map.ot", data, size);
  semexp::fuzz::Expect([&] {
    const auto tree = semexp::io::ReadSemanticTree(path);
    double sum = 0;
    for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it) {
      sum += it.getCoordinate().x() + it->getValue() + it->confidence;
    }
    // A point query, as metrics and audit make (coordinates → keys through the resolution).
    if (const auto* node = tree->search(0.1, -0.2, 0.3)) sum += node->getValue();
    (void)sum;
  });
  return 0;
}
