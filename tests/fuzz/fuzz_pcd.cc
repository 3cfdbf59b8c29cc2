// Annotated clouds RUN/clouds/<ts>.pcd (schemas/cloud.md): io::ReadCloud, binary and
// binary_compressed.
#include "pipeline/io/pcd.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = semexp::fuzz::WriteInput("cloud.pcd", data, size);
  semexp::fuzz::Expect([&] {
    const auto cloud = semexp::io::ReadCloud(path);
    // Touch every point so ASan sees any read past what was filled.
    float sum = 0;
    for (const auto& p : cloud.points)
      sum += p.p_W.x() + p.confidence + static_cast<float>(p.label);
    (void)sum;
  });
  return 0;
}
