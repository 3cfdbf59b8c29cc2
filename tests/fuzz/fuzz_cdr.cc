// CDR messages of a bag (rosbag2/messages.h): the first byte picks the message type, the rest is
// the serialized message. Images go on to the colour / depth conversion the importer does.
#include <array>
#include <string>

#include "pipeline/import/rosbag2/messages.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace rb = semexp::import::rosbag2;
  if (size == 0) return 0;
  static const std::array<std::string, 3> kPoseTypes = {
      "geometry_msgs/msg/PoseStamped", "geometry_msgs/msg/PoseWithCovarianceStamped",
      "nav_msgs/msg/Odometry"};
  const uint8_t kind = data[0] % 6;
  const std::span<const uint8_t> message(data + 1, size - 1);
  const rb::MessageSource source{"bag.mcap", "/topic message 0"};
  semexp::fuzz::Expect([&] {
    switch (kind) {
      case 0: {
        const rb::ImageMsg image = rb::DecodeImage(message, source);
        if (rb::IsDepthEncoding(image.encoding)) {
          rb::ToDepth(image, 1000.0, source);
        } else {
          rb::ToRgb(image, source);
        }
        break;
      }
      case 1:
        rb::CameraFromInfo(rb::DecodeCameraInfo(message, source)).Check("bag.mcap");
        break;
      case 2:
        rb::DecodeTfMessage(message, source);
        break;
      default:
        rb::DecodePose(kPoseTypes[kind - 3], message, source);
        break;
    }
  });
  return 0;
}
