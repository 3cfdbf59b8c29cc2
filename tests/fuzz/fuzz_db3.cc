// rosbag2 sqlite3 storage: rosbag2::ReadDb3Topics and ReadDb3 (every message's bytes touched).
#include "pipeline/import/rosbag2/db3.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace rb = semexp::import::rosbag2;
  const auto path = semexp::fuzz::WriteInput("bag.db3", data, size);
  semexp::fuzz::Expect([&] {
    rb::ReadDb3Topics(path);
    unsigned sum = 0;
    rb::ReadDb3(path, [&](const rb::TopicInfo& topic, int64_t, std::span<const uint8_t> bytes) {
      sum += static_cast<unsigned>(topic.name.size());
      for (const uint8_t b : bytes) sum += b;
    });
    (void)sum;
  });
  return 0;
}
