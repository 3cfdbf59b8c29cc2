// semexp-segment: per-frame labels, confidences and top-k classes for a flight (docs/architecture.md).
#include "pipeline/app/stage.h"
#include "pipeline/stages/segment.h"

int main(int argc, char** argv) {
  semexp::stages::SegmentOptions opts;
  semexp::app::Stage stage("segment",
                           "Segment every frame of RUN/flight into RUN/segmentation: "
                           "labels, confidences and top-3 classes (synthetic noise "
                           "model, ONNX model, precomputed images, or none).");
  CLI::App& cli = stage.cli();
  cli.add_option("--backend", opts.backend,
                 "synthetic (from ground-truth labels) | onnx (--model) | precomputed (--input) "
                 "| none (no labels)")
      ->check(CLI::IsMember({"synthetic", "onnx", "precomputed", "none"}));
  cli.add_option("--seed", opts.seed, "synthetic: seed, mixed with each frame's timestamp");
  cli.add_option("--noise-model", opts.noise_model, "synthetic: noise model YAML");
  cli.add_option("--input", opts.input,
                 "precomputed: directory of <ts>.label.png, <ts>.conf.png [, top-k] (default: "
                 "RUN/segmentation_input)");
  cli.add_option("--model", opts.onnx.model, "onnx: ONNX semantic-segmentation model");
  cli.add_option("--input-size", opts.onnx.input_size,
                 "onnx: square network input in pixels; 0 = the image's own size");
  cli.add_option("--mean", opts.onnx.mean, "onnx: mean subtracted per channel, model's order")
      ->expected(3)
      ->delimiter(',');
  cli.add_option("--scale", opts.onnx.scale, "onnx: input = (pixel - mean) * scale");
  cli.add_option("--channel-order", opts.onnx.channel_order,
                 "onnx: channel order the model expects")
      ->check(CLI::IsMember({"bgr", "rgb"}));
  cli.add_option("--num-classes", opts.onnx.num_classes,
                 "onnx: classes the model must output; 0 = the label set's size");
  cli.add_option("--output", opts.onnx.output,
                 "onnx: the model gives logits (softmax applied) or probabilities")
      ->check(CLI::IsMember({"logits", "probabilities"}));
  return stage.Main(
      argc, argv, [&] { opts.Check(); },
      [&](semexp::app::StageContext& ctx) { semexp::stages::RunSegment(opts, ctx); });
}
