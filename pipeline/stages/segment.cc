#include "pipeline/stages/segment.h"

#include <memory>
#include <vector>

#include "pipeline/app/cli.h"
#include "pipeline/app/stage.h"
#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"
#include "pipeline/core/labels.h"
#include "pipeline/core/paths.h"
#include "pipeline/core/progress.h"
#include "pipeline/db/database.h"
#include "pipeline/io/flight.h"
#include "pipeline/io/precomputed_segmentation.h"
#include "pipeline/io/run_layout.h"
#include "pipeline/io/segmentation_io.h"
#include "pipeline/segmentation/synthetic.h"

namespace semexp::stages {

using namespace semexp::segmentation;  // the algorithms this stage runs

namespace {

// One backend's per-frame work. Frame() appends the files it read to `read`.
class FrameBackend {
 public:
  virtual ~FrameBackend() = default;
  virtual bool HasTopk() const = 0;
  virtual FrameSegmentation Frame(size_t i, std::vector<fs::path>& read) = 0;
};

class SyntheticBackend : public FrameBackend {
 public:
  SyntheticBackend(const SegmentOptions& o, const io::Flight& flight, const LabelSet& labels)
      : flight_(flight),
        labels_(labels),
        seed_(o.seed),
        model_(LoadNoiseModel(o.noise_model, labels)) {
    Require(flight.has_labels, (flight.dir / "labels.txt").string(), "",
            "not found: backend synthetic needs ground-truth labels (use --backend onnx, "
            "precomputed or none)");
  }
  bool HasTopk() const override { return true; }
  FrameSegmentation Frame(size_t i, std::vector<fs::path>& read) override {
    const ImageU8 gt = io::LoadLabels(flight_, i);
    io::CheckLabelIds(gt, flight_.LabelPath(i), labels_);
    const ImageU16 depth = io::LoadDepth(flight_, i);
    read.push_back(flight_.LabelPath(i));
    read.push_back(flight_.DepthPath(i));
    return SegmentSynthetic(model_, flight_.camera, gt, depth,
                            FrameSeed(seed_, flight_.frames[i].timestamp));
  }

 private:
  const io::Flight& flight_;
  const LabelSet& labels_;
  uint64_t seed_;
  NoiseModel model_;
};

class OnnxBackend : public FrameBackend {
 public:
  OnnxBackend(const SegmentOptions& o, const io::Flight& flight, const LabelSet& labels)
      : flight_(flight), segmenter_(o.onnx, labels.name(), static_cast<int>(labels.size())) {}
  bool HasTopk() const override { return true; }
  FrameSegmentation Frame(size_t i, std::vector<fs::path>& read) override {
    read.push_back(flight_.RgbPath(i));
    return segmenter_.Segment(io::LoadRgb(flight_, i));
  }

 private:
  const io::Flight& flight_;
  OnnxSegmenter segmenter_;
};

class PrecomputedBackend : public FrameBackend {
 public:
  PrecomputedBackend(fs::path dir, const io::Flight& flight, const LabelSet& labels)
      : dir_(std::move(dir)), flight_(flight), labels_(labels) {
    Require(fs::is_directory(dir_), dir_.string(), "",
            "precomputed segmentation directory not found (see --input)");
    topk_ = io::PrecomputedHasTopk(dir_, flight.frames.front().timestamp);
  }
  bool HasTopk() const override { return topk_; }
  FrameSegmentation Frame(size_t i, std::vector<fs::path>& read) override {
    const std::string& ts = flight_.frames[i].timestamp;
    FrameSegmentation f =
        io::ReadPrecomputed(dir_, ts, flight_.camera.width, flight_.camera.height, labels_, topk_);
    read.push_back(io::LabelPath(dir_, ts));
    read.push_back(io::ConfidencePath(dir_, ts));
    if (topk_) {
      read.push_back(io::TopkClassPath(dir_, ts));
      read.push_back(io::TopkProbPath(dir_, ts));
    }
    return f;
  }

 private:
  fs::path dir_;
  const io::Flight& flight_;
  const LabelSet& labels_;
  bool topk_ = false;
};

fs::path PrecomputedDir(const SegmentOptions& o, const app::StageContext& ctx) {
  return o.input.empty() ? ctx.run_dir / "segmentation_input" : fs::path(o.input);
}

// The backend, or nullptr for `none`; `read` gets the files its set-up read.
std::unique_ptr<FrameBackend> MakeBackend(const SegmentOptions& o, const app::StageContext& ctx,
                                          const io::Flight& flight, const LabelSet& labels,
                                          std::vector<fs::path>& read) {
  if (o.backend == SegmentBackend::kSynthetic) {
    auto backend = std::make_unique<SyntheticBackend>(o, flight, labels);
    read.push_back(o.noise_model);
    read.push_back(flight.dir / "labels.txt");
    return backend;
  }
  if (o.backend == SegmentBackend::kOnnx) {
    auto backend = std::make_unique<OnnxBackend>(o, flight, labels);
    read.push_back(o.onnx.model);
    return backend;
  }
  if (o.backend == SegmentBackend::kPrecomputed) {
    return std::make_unique<PrecomputedBackend>(PrecomputedDir(o, ctx), flight, labels);
  }
  return nullptr;
}

}  // namespace

void SegmentOptions::Check() const {
  if (backend == SegmentBackend::kOnnx && onnx.model.empty()) {
    throw UsageError("--model", "is required with --backend onnx");
  }
  // An option of another backend means the user meant that backend: say so, do not ignore it.
  if (backend != SegmentBackend::kOnnx && !onnx.model.empty()) {
    throw UsageError("--model", "is only used with --backend onnx");
  }
  if (backend != SegmentBackend::kPrecomputed && !input.empty()) {
    throw UsageError("--input", "is only used with --backend precomputed");
  }
  if (noise_model.empty()) throw UsageError("--noise-model", "expected a file");
  onnx.Check();
}

void RunSegment(const SegmentOptions& o, app::StageContext& ctx) {
  const fs::path flight_dir = io::RunLayout(ctx.run_dir).flight();
  const io::Flight flight = io::ReadFlight(flight_dir);
  const LabelSet labels = LabelSet::LoadNamed(flight.label_set);
  std::vector<fs::path> read = {flight_dir / "flight.yaml", flight_dir / "depth.txt",
                                flight_dir / "rgb.txt", flight_dir / "groundtruth.txt",
                                DataDir() / "labels" / (flight.label_set + ".csv")};
  if (flight.has_iterations) read.push_back(flight_dir / "iterations.txt");
  const std::unique_ptr<FrameBackend> backend = MakeBackend(o, ctx, flight, labels, read);

  const fs::path seg_dir = io::RunLayout(ctx.run_dir).segmentation();
  StagingDir staging(seg_dir);
  io::SegmentationInfo info;
  info.backend = app::ChoiceName(kSegmentBackendNames, o.backend);
  info.label_set = flight.label_set;
  info.has_images = backend != nullptr;
  info.has_topk = backend != nullptr && backend->HasTopk();
  info.frames = flight.frames.size();
  if (backend) {
    Progress progress("segment", flight.frames.size(), ctx.progress);
    for (size_t i = 0; i < flight.frames.size(); ++i) {
      const FrameSegmentation f = backend->Frame(i, read);
      io::WriteFrame(staging.path(), flight.frames[i].timestamp, f);
      progress.Tick();
    }
    progress.Done();
  }
  io::WriteInfo(staging.path(), info);
  staging.Commit();

  db::Transaction tx(*ctx.db);
  for (const fs::path& file : read) ctx.run->AddArtifact(db::Role::kIn, file);
  tx.Commit();
  ctx.run->AddOutputsUnder(seg_dir);
  ctx.Log("segmented " + std::to_string(flight.frames.size()) + " frames (" + info.backend +
          ") into " + seg_dir.string());
}

}  // namespace semexp::stages
