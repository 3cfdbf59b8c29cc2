// Camera files of `semexp-import --camera`: import::ReadCameraFile (OpenCV FileStorage YAML,
// ORB-SLAM settings, ROS calibration YAML, a flight.yaml camera block).
#include "pipeline/import/camera_file.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = semexp::fuzz::WriteInput("camera.yaml", data, size);
  semexp::fuzz::Expect([&] { semexp::import::ReadCameraFile(path); });
  return 0;
}
