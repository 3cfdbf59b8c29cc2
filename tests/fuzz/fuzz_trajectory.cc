// groundtruth.txt / --trajectory: io::ReadTumTrajectory.
#include "pipeline/io/trajectory.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = semexp::fuzz::WriteInput("groundtruth.txt", data, size);
  semexp::fuzz::Expect([&] { semexp::io::ReadTumTrajectory(path); });
  return 0;
}
