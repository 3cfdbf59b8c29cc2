// TUM rgb.txt / depth.txt of `semexp-import tum`: import::ReadTumListing.
#include "pipeline/import/tum.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = semexp::fuzz::WriteInput("rgb.txt", data, size);
  semexp::fuzz::Expect([&] { semexp::import::ReadTumListing(path); });
  return 0;
}
