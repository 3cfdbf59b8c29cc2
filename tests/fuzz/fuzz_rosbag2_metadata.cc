// A bag's metadata.yaml (schemas/import_rosbag2.md): rosbag2::ReadBagMetadata.
#include "pipeline/import/rosbag2/metadata.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = semexp::fuzz::WriteInput("metadata.yaml", data, size);
  semexp::fuzz::Expect([&] { semexp::import::rosbag2::ReadBagMetadata(path); });
  return 0;
}
