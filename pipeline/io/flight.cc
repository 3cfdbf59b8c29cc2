#include "pipeline/io/flight.h"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"
#include "pipeline/io/image_io.h"
#include "pipeline/io/trajectory.h"

namespace semexp::io {
namespace {

constexpr const char* kFormat = "semexp-flight/1";

struct ListingEntry {
  std::string timestamp;
  double time = 0;
  std::string file;
  int line = 0;
};

// "timestamp filename" lines (TUM rgb.txt/depth.txt, our labels.txt/instances.txt).
std::vector<ListingEntry> ReadListing(const fs::path& path) {
  std::ifstream in(path);
  Require(in.good(), path.string(), "", "cannot open listing");
  std::vector<ListingEntry> entries;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ss(line);
    ListingEntry e;
    std::string extra;
    ss >> e.timestamp >> e.file;
    const std::string where = "line " + std::to_string(line_no);
    Require(!e.file.empty() && !(ss >> extra), path.string(), where,
            "expected 2 columns 'timestamp filename'");
    size_t used = 0;
    try {
      e.time = std::stod(e.timestamp, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    Require(used == e.timestamp.size() && std::isfinite(e.time), path.string(),
            where + " timestamp", "expected a number, got '" + e.timestamp + "'");
    Require(entries.empty() || e.time > entries.back().time, path.string(), where + " timestamp",
            "timestamps must increase strictly (" + e.timestamp + " after " +
                (entries.empty() ? "" : entries.back().timestamp) + ")");
    e.line = line_no;
    entries.push_back(e);
  }
  return entries;
}

// Checks that `listing` names exactly the frames, each with its expected file, which must exist.
void CheckListing(const fs::path& flight_dir, const std::string& name, const std::string& subdir,
                  const std::vector<FlightFrame>& frames) {
  const fs::path path = flight_dir / name;
  const auto entries = ReadListing(path);
  Require(entries.size() == frames.size(), path.string(), "",
          "lists " + std::to_string(entries.size()) + " frames, depth.txt lists " +
              std::to_string(frames.size()));
  for (size_t i = 0; i < entries.size(); ++i) {
    const std::string where = "line " + std::to_string(entries[i].line);
    Require(entries[i].timestamp == frames[i].timestamp, path.string(), where + " timestamp",
            "expected " + frames[i].timestamp + " (frame " + std::to_string(i) + " of depth.txt)");
    const std::string expected = subdir + "/" + frames[i].timestamp + ".png";
    Require(entries[i].file == expected, path.string(), where + " filename",
            "expected '" + expected + "', got '" + entries[i].file + "'");
    Require(fs::exists(flight_dir / entries[i].file), path.string(), where,
            "names a missing file '" + entries[i].file + "'");
  }
}

template <typename T>
T YamlField(const YAML::Node& node, const std::string& file, const std::string& field) {
  Require(node.IsDefined() && !node.IsNull(), file, field, "missing field");
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    throw Error(file, field, "has the wrong type");
  }
}

PinholeCamera ReadCamera(const YAML::Node& node, const std::string& file) {
  Require(node.IsMap(), file, "camera", "missing or not a mapping");
  PinholeCamera c;
  c.width = YamlField<int>(node["width"], file, "camera.width");
  c.height = YamlField<int>(node["height"], file, "camera.height");
  c.fx = YamlField<double>(node["fx"], file, "camera.fx");
  c.fy = YamlField<double>(node["fy"], file, "camera.fy");
  c.cx = YamlField<double>(node["cx"], file, "camera.cx");
  c.cy = YamlField<double>(node["cy"], file, "camera.cy");
  c.depth_scale = YamlField<double>(node["depth_scale"], file, "camera.depth_scale");
  c.min_range = YamlField<double>(node["min_range"], file, "camera.min_range");
  c.max_range = YamlField<double>(node["max_range"], file, "camera.max_range");
  c.Check(file);
  return c;
}

std::string Shortest(double value) {
  std::array<char, 64> buf{};
  const auto result = std::to_chars(buf.data(), buf.data() + buf.size(), value);
  return {buf.data(), result.ptr};
}

// flight.yaml, parsed; a parse error names the line.
YAML::Node LoadFlightYaml(const fs::path& dir) {
  const fs::path yaml_path = dir / "flight.yaml";
  const std::string yaml_file = yaml_path.string();
  Require(
      fs::is_directory(dir), dir.string(), "",
      "flight directory not found (run semexp-simulate, semexp-explore or semexp-import first)");
  Require(fs::exists(yaml_path), yaml_file, "", "file not found");
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_file);
  } catch (const YAML::Exception& e) {
    throw Error(yaml_file, "line " + std::to_string(e.mark.line + 1), "YAML parse error: " + e.msg);
  }
  Require(root.IsMap(), yaml_file, "", "expected a YAML mapping");
  return root;
}

// The frames depth.txt lists, each its own iteration until iterations.txt says otherwise.
std::vector<FlightFrame> ReadFrames(const fs::path& dir) {
  std::vector<FlightFrame> frames;
  for (const auto& e : ReadListing(dir / "depth.txt")) {
    FlightFrame frame;
    frame.timestamp = e.timestamp;
    frame.time = e.time;
    frame.iteration = static_cast<int>(frames.size());
    frames.push_back(frame);
  }
  Require(!frames.empty(), (dir / "depth.txt").string(), "", "flight has no frames");
  return frames;
}

// groundtruth.txt: one pose per frame, at the frame's stamp.
void ReadPoses(const fs::path& dir, std::vector<FlightFrame>& frames) {
  const fs::path path = dir / "groundtruth.txt";
  const auto poses = ReadTumTrajectory(path);
  Require(poses.size() == frames.size(), path.string(), "",
          "has " + std::to_string(poses.size()) + " poses for " + std::to_string(frames.size()) +
              " frames");
  for (size_t i = 0; i < poses.size(); ++i) {
    Require(poses[i].timestamp == frames[i].timestamp, path.string(),
            "pose " + std::to_string(i) + " timestamp",
            "expected " + frames[i].timestamp + ", got " + poses[i].timestamp);
    frames[i].T_W_C = poses[i].T_W_C;
  }
}

// The file flight.yaml's 'iterations' names: "timestamp iteration" lines, one per frame, never
// decreasing along the flight.
void ReadIterations(const fs::path& path, std::vector<FlightFrame>& frames) {
  std::ifstream in(path);
  Require(in.good(), path.string(), "", "cannot open (named by flight.yaml 'iterations')");
  std::map<std::string, int> by_stamp;
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    std::istringstream ss(line);
    std::string stamp;
    if (!(ss >> stamp) || stamp[0] == '#') continue;
    int iteration = -1;
    Require(static_cast<bool>(ss >> iteration) && iteration >= 0, path.string(),
            "line " + std::to_string(line_no),
            "expected 'timestamp iteration' with iteration >= 0");
    by_stamp[stamp] = iteration;
  }
  int previous = 0;
  for (auto& frame : frames) {
    auto it = by_stamp.find(frame.timestamp);
    Require(it != by_stamp.end(), path.string(), frame.timestamp, "frame has no iteration");
    Require(it->second >= previous, path.string(), frame.timestamp, "iterations must not decrease");
    frame.iteration = previous = it->second;
  }
}

}  // namespace

Flight ReadFlight(const fs::path& dir) {
  Flight flight;
  flight.dir = dir;
  const std::string yaml_file = (dir / "flight.yaml").string();
  YAML::Node root =
      LoadFlightYaml(dir);  // not const: a missing key reads as undefined, not invalid
  const auto format = YamlField<std::string>(root["format"], yaml_file, "format");
  Require(format == kFormat, yaml_file, "format",
          std::string("expected '") + kFormat + "', got '" + format + "'");
  flight.camera = ReadCamera(root["camera"], yaml_file);
  if (root["label_set"])
    flight.label_set = YamlField<std::string>(root["label_set"], yaml_file, "label_set");
  if (root["world"]) flight.world = YamlField<std::string>(root["world"], yaml_file, "world");

  // depth.txt defines the frames; every other listing must name the same stamps.
  flight.frames = ReadFrames(dir);
  CheckListing(dir, "depth.txt", "depth", flight.frames);
  CheckListing(dir, "rgb.txt", "rgb", flight.frames);
  ReadPoses(dir, flight.frames);
  flight.has_labels = fs::exists(dir / "labels.txt");
  if (flight.has_labels) CheckListing(dir, "labels.txt", "labels", flight.frames);
  flight.has_instances = fs::exists(dir / "instances.txt");
  if (flight.has_instances) CheckListing(dir, "instances.txt", "instances", flight.frames);
  if (root["iterations"]) {
    const auto name = YamlField<std::string>(root["iterations"], yaml_file, "iterations");
    ReadIterations(dir / name, flight.frames);
    flight.has_iterations = true;
  }
  return flight;
}

namespace {

template <typename ImageT>
ImageT CheckedSize(ImageT image, const fs::path& path, const PinholeCamera& camera) {
  Require(image.SameSize(camera.width, camera.height), path.string(), "size",
          "expected " + std::to_string(camera.width) + "x" + std::to_string(camera.height) +
              " (flight.yaml camera), got " + std::to_string(image.width) + "x" +
              std::to_string(image.height));
  return image;
}

}  // namespace

ImageU8 LoadRgb(const Flight& f, size_t i) {
  return CheckedSize(ReadPngRgb(f.RgbPath(i)), f.RgbPath(i), f.camera);
}
ImageU16 LoadDepth(const Flight& f, size_t i) {
  return CheckedSize(ReadPngGray16(f.DepthPath(i)), f.DepthPath(i), f.camera);
}
ImageU8 LoadLabels(const Flight& f, size_t i) {
  return CheckedSize(ReadPngGray8(f.LabelPath(i)), f.LabelPath(i), f.camera);
}
ImageU16 LoadInstances(const Flight& f, size_t i) {
  return CheckedSize(ReadPngGray16(f.InstancePath(i)), f.InstancePath(i), f.camera);
}

FlightWriter::FlightWriter(fs::path dir, const Flight& header) : dir_(std::move(dir)) {
  flight_ = header;
  flight_.frames.clear();
  flight_.dir = dir_;
  flight_.camera.Check(dir_.string());
  for (const char* sub : {"rgb", "depth"}) EnsureWritableDir(dir_ / sub);
}

void FlightWriter::AddFrame(const FlightFrame& frame, const ImageU8& rgb, const ImageU16& depth,
                            const ImageU8* labels, const ImageU16* instances) {
  const size_t i = flight_.frames.size();
  if (i == 0) {
    flight_.has_labels = labels != nullptr;
    flight_.has_instances = instances != nullptr;
    if (flight_.has_labels) EnsureWritableDir(dir_ / "labels");
    if (flight_.has_instances) EnsureWritableDir(dir_ / "instances");
  }
  Require(
      (labels != nullptr) == flight_.has_labels && (instances != nullptr) == flight_.has_instances,
      dir_.string(), frame.timestamp, "every frame must carry the same kinds of images");
  flight_.frames.push_back(frame);
  WritePng(flight_.RgbPath(i), rgb);
  WritePng(flight_.DepthPath(i), depth);
  if (labels != nullptr) WritePng(flight_.LabelPath(i), *labels);
  if (instances != nullptr) WritePng(flight_.InstancePath(i), *instances);
}

void FlightWriter::Finish() {
  auto listing = [&](const char* name, const char* sub, const char* what) {
    std::string text =
        std::string("# ") + what + "\n# file: 'semexp flight'\n# timestamp filename\n";
    for (const auto& f : flight_.frames)
      text += f.timestamp + " " + sub + "/" + f.timestamp + ".png\n";
    WriteFileAtomic(dir_ / name, text);
  };
  listing("rgb.txt", "rgb", "color images");
  listing("depth.txt", "depth", "depth images");
  if (flight_.has_labels) listing("labels.txt", "labels", "class label images (class id + 1)");
  if (flight_.has_instances) listing("instances.txt", "instances", "instance id images");

  std::string gt =
      "# ground truth trajectory (T_world_camera, camera optical axes)\n"
      "# timestamp tx ty tz qx qy qz qw\n";
  for (const auto& f : flight_.frames) gt += FormatTumLine(f.timestamp, f.T_W_C) + "\n";
  WriteFileAtomic(dir_ / "groundtruth.txt", gt);

  if (flight_.has_iterations) {
    std::string it = "# timestamp iteration\n";
    for (const auto& f : flight_.frames)
      it += f.timestamp + " " + std::to_string(f.iteration) + "\n";
    WriteFileAtomic(dir_ / "iterations.txt", it);
  }

  const PinholeCamera& c = flight_.camera;
  std::string yaml = std::string("format: ") + kFormat + "\n";
  yaml += "camera: {width: " + std::to_string(c.width) + ", height: " + std::to_string(c.height) +
          ", fx: " + Shortest(c.fx) + ", fy: " + Shortest(c.fy) + ", cx: " + Shortest(c.cx) +
          ", cy: " + Shortest(c.cy) + ",\n         depth_scale: " + Shortest(c.depth_scale) +
          ", min_range: " + Shortest(c.min_range) + ", max_range: " + Shortest(c.max_range) + "}\n";
  yaml += "label_set: " + flight_.label_set + "\n";
  if (flight_.has_iterations) yaml += "iterations: iterations.txt\n";
  if (!flight_.world.empty()) yaml += "world: " + flight_.world + "\n";
  WriteFileAtomic(dir_ / "flight.yaml", yaml);
}

}  // namespace semexp::io
