// A flight directory (schemas/flight.md): io::ReadFlight. The input is up to five files
// separated by lines "====": flight.yaml, depth.txt, rgb.txt, groundtruth.txt, iterations.txt
// (a missing part is a missing file). Images are only checked to exist, so empty files stand in
// for the stamps the seeds use.
#include <array>
#include <string>

#include "pipeline/io/flight.h"
#include "tests/fuzz/fuzz_input.h"

namespace {

namespace fz = semexp::fuzz;

constexpr std::array<const char*, 5> kFiles = {"flight.yaml", "depth.txt", "rgb.txt",
                                               "groundtruth.txt", "iterations.txt"};

const fz::fs::path& FlightDir() {
  static const fz::fs::path dir = [] {
    const fz::fs::path d = fz::Dir() / "flight";
    for (const char* sub : {"rgb", "depth", "labels", "instances"}) {
      fz::fs::create_directories(d / sub);
      for (const char* stamp : {"0", "1", "2", "0.000000", "0.200000", "1.000000"}) {
        fz::WriteFile(d / sub / (std::string(stamp) + ".png"), {});
      }
    }
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fz::fs::path& dir = FlightDir();
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const std::string_view separator = "\n====\n";
  size_t begin = 0;
  for (size_t i = 0; i < kFiles.size(); ++i) {
    const fz::fs::path path = dir / kFiles[i];
    if (begin > input.size()) {
      std::error_code ec;
      fz::fs::remove(path, ec);
      continue;
    }
    size_t end = input.find(separator, begin);
    if (end == std::string_view::npos) end = input.size();
    fz::WriteFile(path, {data + begin, end - begin});
    begin = end + separator.size();
  }
  fz::Expect([&] { semexp::io::ReadFlight(dir); });
  return 0;
}
