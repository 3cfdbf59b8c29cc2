// rosbag2 MCAP storage: rosbag2::ReadMcap (every message's bytes touched) and ReadMcapTopics.
#include "pipeline/import/rosbag2/mcap.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace rb = semexp::import::rosbag2;
  const auto path = semexp::fuzz::WriteInput("bag.mcap", data, size);
  semexp::fuzz::Expect([&] {
    unsigned sum = 0;
    rb::ReadMcap(path, [&](const rb::TopicInfo& topic, int64_t, std::span<const uint8_t> bytes) {
      sum += static_cast<unsigned>(topic.name.size() + topic.type.size());
      for (const uint8_t b : bytes) sum += b;
    });
    (void)sum;
    rb::ReadMcapTopics(path);
  });
  return 0;
}
