// semexp-annotate: annotated world-frame point clouds from depth, poses and segmentation
// (schemas/cloud.md).
#include "pipeline/app/stage.h"
#include "pipeline/stages/annotate.h"

int main(int argc, char** argv) {
  semexp::stages::AnnotateOptions opts;
  semexp::app::Stage stage("annotate",
                           "Back-project each depth image into world-frame points with the "
                           "segmentation's class, class colour and confidence (RUN/clouds/*.pcd).");
  CLI::App& cli = stage.cli();
  cli.add_option("--far", opts.cloud.far,
                 "Depth beyond the camera's max_range: carve = keep with label 0 (fusion carves "
                 "free space up to max range), drop = drop")
      ->check(CLI::IsMember({"carve", "drop"}));
  cli.add_option("--downsample", opts.cloud.downsample,
                 "Label-safe voxel downsampling: voxel size in metres, 0 = off");
  cli.add_option("--pcd-data", opts.pcd_data,
                 "PCD DATA of the clouds: binary_compressed = PCL's LZF format (about a third "
                 "of the size), binary = uncompressed")
      ->check(CLI::IsMember({"binary_compressed", "binary"}));
  cli.add_option("--keep-segmentation", opts.keep_segmentation,
                 "Keep RUN/segmentation after a successful annotate (true|false; false removes "
                 "it: only annotate reads it)");
  return stage.Main(
      argc, argv, [&] { opts.Check(); },
      [&](semexp::app::StageContext& ctx) { semexp::stages::RunAnnotate(opts, ctx); });
}
