// World JSON (schemas/world.md): world::LoadWorld, then what every consumer does first with a
// world (the start point test and triangulation).
#include "pipeline/world/world.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fz = semexp::fuzz;
  // A mesh part names a file beside the world: one small valid mesh is there to be found.
  static const bool mesh = [] {
    const std::string obj =
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n";
    fz::WriteFile(fz::Dir() / "m.obj", {reinterpret_cast<const uint8_t*>(obj.data()), obj.size()});
    return true;
  }();
  (void)mesh;
  const auto path = fz::WriteInput("world.json", data, size);
  fz::Expect([&] {
    const auto world = semexp::world::LoadWorld(path);
    (void)semexp::world::Triangulate(world, 8);
  });
  return 0;
}
