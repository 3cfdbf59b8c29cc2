#pragma once

#include <filesystem>
#include <string>

#include "pipeline/core/camera.h"
#include "pipeline/core/image.h"

namespace semexp::app {
struct StageContext;
}

namespace semexp::stages {

// Options of semexp-simulate (defaults: the paper's camera; schemas/options.md).
struct SimulateOptions {
  std::string world;          // world JSON (data/worlds/*.json)
  std::string trajectory;     // TUM trajectory: timestamp tx ty tz qx qy qz qw (T_W_C, optical)
  int width = 640;            // image width in pixels
  int height = 480;           // image height in pixels
  double hfov_deg = 60.0;     // horizontal field of view; fx = fy = width / 2 / tan(hfov / 2)
  double depth_scale = 5000;  // depth PNG value per metre
  double min_range = 0.3;     // flight.yaml min_range: the mapping stages ignore nearer depth
  double max_range = 5.0;     // flight.yaml max_range: sensor range for mapping and gains
  double clip_near = 0.3;     // the simulated sensor sees no surface nearer than this (m)
  double clip_far = 8.0;      // ... nor farther than this (m; the authors' camera clipped at 8 m)
  int segments = 32;          // facets around cylinders and spheres

  PinholeCamera Camera() const;
  // Throws UsageError naming the option.
  void Check() const;
};

// Renders the flight along the trajectory into RUN/flight (atomically) and records frames and
// artifacts in run.db.
void RunSimulate(const SimulateOptions& options, app::StageContext& ctx);

}  // namespace semexp::stages
