#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/core/labels.h"

namespace semexp::segmentation {

namespace fs = std::filesystem;

// A plausible wrong class for a true class, with its relative weight.
struct Partner {
  int cls = 0;
  double weight = 0;
};

// The synthetic backend's noise model (data/segmentation/synthetic.yaml, schemas/segmentation.md).
// Pixel-valued parameters are for an image `reference_width` pixels wide and scale with the
// image width, so a model behaves alike at 160 and 640 pixels.
struct NoiseModel {
  double reference_width = 0;  // image width the *_px parameters are given for

  // f_dist(r) = peak · exp(-falloff · max(0, r - full_range)), r = range to the point (m).
  double peak = 0;
  double full_range = 0;
  double falloff = 0;
  // f_angle(θ) = max(floor, cos θ)^exponent, θ = angle between viewing ray and surface normal.
  double angle_exponent = 0;
  double angle_floor = 0;
  // f_boundary(b) = 1 - drop · exp(-b / width), b = pixels to the nearest label boundary.
  double boundary_drop = 0;
  double boundary_width_px = 0;
  // Additive low-frequency noise: uniform in ±amplitude on a grid of cell_px, bilinear between.
  double noise_amplitude = 0;
  double noise_cell_px = 0;
  // c = clamp(f_dist · f_angle · f_boundary + noise, min, max).
  double confidence_min = 0;
  double confidence_max = 0;
  // A region (connected ground-truth component within a region_px grid cell) whose mean
  // confidence m < threshold takes a partner class with probability
  // max_probability · min(1, (threshold - m) / (threshold - full)).
  double confusion_threshold = 0;
  double confusion_full = 0;
  double confusion_max_probability = 0;
  double region_px = 0;  // 0: regions are whole connected components
  // Ranks 2 and 3 get these shares of the remaining mass 1 - c (capped by the rank above).
  double second_share = 0;
  double third_share = 0;

  // Partners by true class id (size = label set size), most plausible first.
  std::vector<std::vector<Partner>> partners;
};

// Reads and checks a noise model against `labels`. Every key is required and unknown keys are
// errors; throws Error(file, "section.key", ...) naming the offending key.
NoiseModel LoadNoiseModel(const fs::path& file, const LabelSet& labels);

// data/segmentation/synthetic.yaml in the data directory (DataDir()).
std::string DefaultNoiseModelPath();

}  // namespace semexp::segmentation
