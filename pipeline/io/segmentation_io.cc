#include "pipeline/io/segmentation_io.h"

#include <yaml-cpp/yaml.h>

#include <cmath>

#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"
#include "pipeline/io/image_io.h"

namespace semexp::io {

using segmentation::FrameSegmentation;
using segmentation::kTopK;

namespace {

constexpr const char* kFormat = "semexp-segmentation/1";

template <typename ImageT>
ImageT Checked(ImageT image, const fs::path& path, int width, int height, int channels) {
  Require(image.SameSize(width, height), path.string(), "size",
          "expected " + std::to_string(width) + "x" + std::to_string(height) +
              " (the flight's camera), got " + std::to_string(image.width) + "x" +
              std::to_string(image.height));
  Require(image.channels == channels, path.string(), "channels",
          "expected " + std::to_string(channels) + ", got " + std::to_string(image.channels));
  return image;
}

}  // namespace

fs::path LabelPath(const fs::path& d, const std::string& ts) { return d / (ts + ".label.png"); }
fs::path ConfidencePath(const fs::path& d, const std::string& ts) { return d / (ts + ".conf.png"); }
fs::path TopkClassPath(const fs::path& d, const std::string& ts) {
  return d / (ts + ".topk_class.png");
}
fs::path TopkProbPath(const fs::path& d, const std::string& ts) {
  return d / (ts + ".topk_prob.png");
}

void WriteInfo(const fs::path& seg_dir, const SegmentationInfo& info) {
  std::string yaml = std::string("format: ") + kFormat + "\n";
  yaml += "backend: " + info.backend + "\n";
  yaml += "label_set: " + info.label_set + "\n";
  yaml += std::string("images: ") + (info.has_images ? "true" : "false") + "\n";
  yaml += std::string("topk: ") + (info.has_topk ? std::to_string(kTopK) : "0") + "\n";
  yaml += "frames: " + std::to_string(info.frames) + "\n";
  WriteFileAtomic(seg_dir / "segmentation.yaml", yaml);
}

SegmentationInfo ReadInfo(const fs::path& seg_dir) {
  const fs::path path = seg_dir / "segmentation.yaml";
  const std::string file = path.string();
  Require(fs::exists(path), file, "", "not found (run semexp-segment first)");
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw Error(file, "line " + std::to_string(e.mark.line + 1), "YAML parse error: " + e.msg);
  }
  auto field = [&](const char* key) {
    const YAML::Node node = root[key];
    Require(node.IsDefined() && node.IsScalar(), file, key, "missing field");
    return node;
  };
  Require(field("format").as<std::string>() == kFormat, file, "format",
          std::string("expected '") + kFormat + "'");
  SegmentationInfo info;
  try {
    info.backend = field("backend").as<std::string>();
    info.label_set = field("label_set").as<std::string>();
    info.has_images = field("images").as<bool>();
    const int k = field("topk").as<int>();
    Require(k == 0 || k == kTopK, file, "topk", "expected 0 or " + std::to_string(kTopK));
    info.has_topk = k == kTopK;
    info.frames = field("frames").as<size_t>();
  } catch (const YAML::Exception&) {
    throw Error(file, "", "a field has the wrong type");
  }
  return info;
}

void WriteFrame(const fs::path& seg_dir, const std::string& ts, const FrameSegmentation& f) {
  io::WritePng(LabelPath(seg_dir, ts), f.labels);
  io::WritePng(ConfidencePath(seg_dir, ts), f.confidence);
  if (!f.topk_class.empty()) {
    io::WritePng(TopkClassPath(seg_dir, ts), f.topk_class);
    io::WritePng(TopkProbPath(seg_dir, ts), f.topk_prob);
  }
}

FrameSegmentation ReadFrame(const fs::path& seg_dir, const SegmentationInfo& info,
                            const std::string& ts, int width, int height) {
  FrameSegmentation f;
  f.labels =
      Checked(io::ReadPngGray8(LabelPath(seg_dir, ts)), LabelPath(seg_dir, ts), width, height, 1);
  f.confidence = Checked(io::ReadPngGray16(ConfidencePath(seg_dir, ts)),
                         ConfidencePath(seg_dir, ts), width, height, 1);
  if (info.has_topk) {
    f.topk_class = Checked(io::ReadPng8(TopkClassPath(seg_dir, ts), kTopK),
                           TopkClassPath(seg_dir, ts), width, height, kTopK);
    f.topk_prob = Checked(io::ReadPng16(TopkProbPath(seg_dir, ts), kTopK),
                          TopkProbPath(seg_dir, ts), width, height, kTopK);
  }
  return f;
}

}  // namespace semexp::io
