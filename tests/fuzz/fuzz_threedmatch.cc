// 3DMatch camera-intrinsics.txt and frame-NNNNNN.pose.txt: the first byte picks the reader.
#include "pipeline/import/threedmatch.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fz = semexp::fuzz;
  if (size == 0) return 0;
  const bool pose = (data[0] & 1) != 0;
  const auto path =
      fz::WriteInput(pose ? "frame-000000.pose.txt" : "camera-intrinsics.txt", data + 1, size - 1);
  fz::Expect([&] {
    if (pose) {
      semexp::import::ReadThreeDMatchPose(path);
    } else {
      semexp::import::ReadThreeDMatchIntrinsics(path);
    }
  });
  return 0;
}
