#include "pipeline/stages/annotate.h"

#include <optional>
#include <string>

#include "pipeline/app/stage.h"
#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"
#include "pipeline/core/progress.h"
#include "pipeline/io/flight.h"
#include "pipeline/io/run_layout.h"
#include "pipeline/io/segmentation_io.h"

namespace semexp::stages {

using namespace semexp::cloud;  // the algorithms this stage runs

void AnnotateOptions::Check() const { cloud.Check(); }

namespace {

// A label image names classes the label set does not have: the segmentation was made with
// another label set (or is corrupt). Colours and fusion need every class, so fail here, naming
// the image, rather than in the PCD writer.
void CheckClasses(const ImageU8& image, const fs::path& path, const LabelSet& labels) {
  for (int v = 0; v < image.height; ++v) {
    for (int u = 0; u < image.width; ++u) {
      for (int c = 0; c < image.channels; ++c) {
        const int value = image.at(u, v, c);
        if (value == 0 || labels.Contains(value - 1)) continue;  // no message built per pixel
        throw Error(path.string(), "pixel (" + std::to_string(u) + ", " + std::to_string(v) + ")",
                    "class id + 1 = " + std::to_string(value) + " is not in label set '" +
                        labels.name() + "' (" + std::to_string(labels.size()) + " classes)");
      }
    }
  }
}

}  // namespace

void RunAnnotate(const AnnotateOptions& options, app::StageContext& ctx) {
  const io::RunLayout run(ctx.run_dir);
  const fs::path flight_dir = run.flight();
  const fs::path seg_dir = run.segmentation();
  const io::Flight flight = io::ReadFlight(flight_dir);
  Require(fs::is_directory(seg_dir), seg_dir.string(), "", "not found (run semexp-segment first)");
  const io::SegmentationInfo info = io::ReadInfo(seg_dir);
  const std::string info_file = (seg_dir / "segmentation.yaml").string();
  Require(info.label_set == flight.label_set, info_file, "label_set",
          "is '" + info.label_set + "' but the flight's is '" + flight.label_set +
              "' (rerun semexp-segment)");
  Require(info.frames == flight.frames.size(), info_file, "frames",
          "segmented " + std::to_string(info.frames) + " frames, the flight has " +
              std::to_string(flight.frames.size()) + " (rerun semexp-segment)");
  const LabelSet labels = LabelSet::LoadNamed(flight.label_set);
  const bool has_labels = info.backend != "none" && info.has_images;
  ctx.run->AddInputsUnder(flight_dir);
  ctx.run->AddInputsUnder(seg_dir);

  const PinholeCamera& camera = flight.camera;
  StagingDir staging(run.clouds());
  Progress progress("annotate", flight.frames.size(), ctx.progress);
  io::CloudWriter writer(labels, options.pcd_data);
  size_t points = 0;
  for (size_t i = 0; i < flight.frames.size(); ++i) {
    const std::string& ts = flight.frames[i].timestamp;
    const ImageU16 depth = io::LoadDepth(flight, i);
    std::optional<segmentation::FrameSegmentation> seg;
    if (has_labels) {
      seg = io::ReadFrame(seg_dir, info, ts, camera.width, camera.height);
      CheckClasses(seg->labels, io::LabelPath(seg_dir, ts), labels);
      if (info.has_topk) {
        CheckClasses(seg->topk_class, io::TopkClassPath(seg_dir, ts), labels);
      }
    }
    AnnotatedCloud cloud =
        Backproject(camera, flight.frames[i].T_W_C, depth, seg ? &*seg : nullptr, options.cloud);
    if (options.cloud.downsample > 0) cloud = VoxelDownsample(cloud, options.cloud.downsample);
    points += cloud.points.size();
    writer.Write(staging.path() / (ts + ".pcd"), cloud);
    progress.Tick();
  }
  progress.Done();
  staging.Commit();

  const fs::path clouds_dir = run.clouds();
  ctx.run->AddOutputsUnder(clouds_dir);
  // The segmentation is an intermediate once the clouds are published (a rerun of annotate
  // re-makes it with semexp-segment first).
  if (!options.keep_segmentation) fs::remove_all(seg_dir);
  ctx.Log("wrote " + std::to_string(flight.frames.size()) + " clouds (" + std::to_string(points) +
          " points) to " + clouds_dir.string() +
          (options.keep_segmentation ? "" : "; segmentation removed"));
}

}  // namespace semexp::stages
