#include "pipeline/io/flight.h"

#include <gtest/gtest.h>

#include "pipeline/core/error.h"
#include "pipeline/io/image_io.h"
#include "pipeline/io/trajectory.h"
#include "tests/support/temp_dir.h"

namespace semexp::io {
namespace {

using semexp::testing::ReadText;
using semexp::testing::TempDir;
using semexp::testing::WriteText;

constexpr int kW = 8;
constexpr int kH = 6;

struct Frames {
  std::vector<FlightFrame> frames;
  std::vector<ImageU8> rgb;
  std::vector<ImageU16> depth;
  std::vector<ImageU8> labels;
  std::vector<ImageU16> instances;
};

Frames MakeFrames() {
  Frames f;
  for (int i = 0; i < 3; ++i) {
    FlightFrame frame;
    frame.timestamp = FormatTimestamp(0.2 * i);
    frame.time = 0.2 * i;
    frame.iteration = i / 2;
    frame.T_W_C = CameraFromYaw({0.25 * i, -1.5, 1.125}, 0.5 * i);
    f.frames.push_back(frame);
    ImageU8 rgb(kW, kH, 3);
    ImageU16 depth(kW, kH);
    ImageU8 labels(kW, kH);
    ImageU16 instances(kW, kH);
    for (size_t p = 0; p < depth.data.size(); ++p) {
      depth.data[p] = static_cast<uint16_t>(1000 * i + 37 * p);
      labels.data[p] = static_cast<uint8_t>((p + i) % 151);
      instances.data[p] = static_cast<uint16_t>(300 + p);
      for (size_t c = 0; c < 3; ++c) rgb.data[p * 3 + c] = static_cast<uint8_t>(p * 7 + c * 50 + i);
    }
    f.rgb.push_back(rgb);
    f.depth.push_back(depth);
    f.labels.push_back(labels);
    f.instances.push_back(instances);
  }
  return f;
}

Flight Header() {
  Flight header;
  header.camera.width = kW;
  header.camera.height = kH;
  header.camera.fx = 7.123456789;
  header.camera.fy = 7.5;
  header.camera.cx = 3.5;
  header.camera.cy = 2.75;
  header.camera.max_range = 4.5;
  header.world = "tiny";
  header.has_iterations = true;
  return header;
}

void WriteFlight(const fs::path& dir) {
  const Frames f = MakeFrames();
  FlightWriter writer(dir, Header());
  for (size_t i = 0; i < f.frames.size(); ++i) {
    writer.AddFrame(f.frames[i], f.rgb[i], f.depth[i], &f.labels[i], &f.instances[i]);
  }
  writer.Finish();
}

TEST(Flight, WriterThenReaderGivesTheSameFlight) {
  TempDir dir;
  WriteFlight(dir / "flight");
  const Flight flight = ReadFlight(dir / "flight");
  const Frames f = MakeFrames();
  const Flight header = Header();
  EXPECT_EQ(flight.camera.width, kW);
  EXPECT_EQ(flight.camera.fx, header.camera.fx);  // shortest round-trip formatting: exact
  EXPECT_EQ(flight.camera.cy, header.camera.cy);
  EXPECT_EQ(flight.camera.max_range, 4.5);
  EXPECT_EQ(flight.world, "tiny");
  EXPECT_TRUE(flight.has_labels && flight.has_instances && flight.has_iterations);
  ASSERT_EQ(flight.frames.size(), 3U);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(flight.frames[i].timestamp, f.frames[i].timestamp);
    EXPECT_EQ(flight.frames[i].iteration, f.frames[i].iteration);
    EXPECT_TRUE(flight.frames[i].T_W_C.isApprox(f.frames[i].T_W_C, 1e-8));
    EXPECT_EQ(LoadRgb(flight, i).data, f.rgb[i].data);
    EXPECT_EQ(LoadDepth(flight, i).data, f.depth[i].data);
    EXPECT_EQ(LoadLabels(flight, i).data, f.labels[i].data);
    EXPECT_EQ(LoadInstances(flight, i).data, f.instances[i].data);
  }
  // Reading and writing again reproduces every listing byte for byte.
  FlightWriter again(dir / "copy", flight);
  for (size_t i = 0; i < 3; ++i) {
    const ImageU8 labels = LoadLabels(flight, i);
    const ImageU16 instances = LoadInstances(flight, i);
    again.AddFrame(flight.frames[i], LoadRgb(flight, i), LoadDepth(flight, i), &labels, &instances);
  }
  again.Finish();
  for (const char* name : {"flight.yaml", "rgb.txt", "depth.txt", "groundtruth.txt", "labels.txt",
                           "instances.txt", "iterations.txt", "depth/0.200000.png"}) {
    EXPECT_EQ(ReadText(dir / "flight" / name), ReadText(dir / "copy" / name)) << name;
  }
}

TEST(Flight, EncodeDepthRoundsAndRejects) {
  EXPECT_EQ(EncodeDepth(1.0F, 5000), 5000);
  EXPECT_EQ(EncodeDepth(0.00011F, 5000), 1);
  EXPECT_EQ(EncodeDepth(0.0F, 5000), 0);
  EXPECT_EQ(EncodeDepth(-1.0F, 5000), 0);
  EXPECT_EQ(EncodeDepth(14.0F, 5000), 0);  // beyond 65535 / 5000 m: no data, not a wrapped value
  EXPECT_EQ(EncodeDepth(std::nanf(""), 5000), 0);
}

// The message of the Error `fn` throws ("" if none).
template <typename Fn>
std::string ErrorOf(Fn fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

void Replace(const fs::path& path, const std::string& from, const std::string& to) {
  std::string text = ReadText(path);
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  WriteText(path, text);
}

TEST(Flight, BadFlightYamlNamesTheField) {
  TempDir dir;
  const fs::path flight = dir / "flight";
  WriteFlight(flight);
  Replace(flight / "flight.yaml", "fx: 7.123456789, ", "");
  EXPECT_NE(ErrorOf([&] { ReadFlight(flight); }).find("flight.yaml: camera.fx: missing field"),
            std::string::npos);
  Replace(flight / "flight.yaml", "fy: 7.5", "fx: -1, fy: 7.5");
  EXPECT_NE(ErrorOf([&] { ReadFlight(flight); }).find("camera.fx: expected a finite value > 0"),
            std::string::npos);
  WriteText(flight / "flight.yaml", "format: semexp-flight/1\ncamera: {width: 8\n");
  EXPECT_NE(ErrorOf([&] { ReadFlight(flight); }).find("YAML parse error"), std::string::npos);
  WriteText(flight / "flight.yaml", "format: semexp-flight/1\nlabel_set: ade20k150\n");
  EXPECT_NE(
      ErrorOf([&] { ReadFlight(flight); }).find("flight.yaml: camera: missing or not a mapping"),
      std::string::npos);
}

TEST(Flight, ListingsMustMatchAndNameExistingFiles) {
  TempDir dir;
  const fs::path flight = dir / "flight";
  WriteFlight(flight);
  fs::remove(flight / "rgb" / "0.200000.png");
  EXPECT_NE(ErrorOf([&] {
              ReadFlight(flight);
            }).find("rgb.txt: line 5: names a missing file 'rgb/0.200000.png'"),
            std::string::npos);
  WriteFlight(flight);
  Replace(flight / "depth.txt", "0.400000 depth", "0.100000 depth");
  EXPECT_NE(ErrorOf([&] {
              ReadFlight(flight);
            }).find("depth.txt: line 6 timestamp: timestamps must increase"),
            std::string::npos);
  WriteFlight(flight);
  Replace(flight / "groundtruth.txt", " 1.125000 ", " nan ");
  EXPECT_NE(ErrorOf([&] {
              ReadFlight(flight);
            }).find("groundtruth.txt: line 3 tz: expected a finite number"),
            std::string::npos);
}

TEST(Flight, ImagesAreCheckedForDepthSizeAndIntegrity) {
  TempDir dir;
  const fs::path flight_dir = dir / "flight";
  WriteFlight(flight_dir);
  const Flight flight = ReadFlight(flight_dir);
  // An 8-bit PNG where 16-bit depth belongs.
  WritePng(flight.DepthPath(0), ImageU8(kW, kH));
  EXPECT_NE(ErrorOf([&] {
              LoadDepth(flight, 0);
            }).find("0.000000.png: bit depth: expected a 16-bit PNG, got 8-bit"),
            std::string::npos);
  // A truncated PNG.
  const std::string bytes = ReadText(flight.DepthPath(1));
  WriteText(flight.DepthPath(1), bytes.substr(0, bytes.size() / 2));
  EXPECT_NE(ErrorOf([&] { LoadDepth(flight, 1); }).find("not a readable PNG"), std::string::npos);
  // A label image of the wrong size.
  WritePng(flight.LabelPath(2), ImageU8(kW + 1, kH));
  EXPECT_NE(ErrorOf([&] {
              LoadLabels(flight, 2);
            }).find("size: expected 8x6 (flight.yaml camera), got 9x6"),
            std::string::npos);
}

}  // namespace
}  // namespace semexp::io
