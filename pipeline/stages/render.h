#pragma once

#include <string>
#include <utility>
#include <vector>

#include "pipeline/core/image.h"
#include "pipeline/render/renderer.h"
#include "pipeline/render/view.h"

namespace semexp::app {
struct StageContext;
}

namespace semexp::stages {

// --view's names.
inline const std::vector<std::pair<std::string, render::CameraPlacement>> kCameraPlacementNames = {
    {"oblique", render::CameraPlacement::kOblique}, {"top", render::CameraPlacement::kTop}};

// Options of semexp-render (schemas/figures.md).
struct RenderOptions {
  render::CameraPlacement view = render::CameraPlacement::kOblique;  // --view oblique | top
  int width = 1600;                                                  // image width in pixels
  int height = 1200;                                                 // image height in pixels
  bool snapshots = true;  // also render every RUN/map/snapshots/iter_NNNN.ot
  bool path = true;       // draw the flown path and the viewpoint arrows
  // Also plot run.db's metrics (coverage, voxel types, classes) into figures/plots/ with
  // gnuplot; needs semexp-metrics to have run.
  bool plots = true;
  // Also write the interactive viewer's data (figures/viewer_map.js, viewer_history.js) from
  // the map-state log and the voxel history (schemas/viewer.md).
  bool viewer = true;

  // Throws UsageError naming the option.
  void Check() const;
};

// Renders RUN/map/map.ot → RUN/figures/map.png and every snapshot iter_NNNN.ot
// → RUN/figures/snapshot_iter_NNNN.png (path up to that iteration), all from
// one camera framing the final map and the whole path, and (options.plots) the
// metric plots into RUN/figures/plots/, atomically (the figures directory is
// replaced).
void RunRender(const RenderOptions& options, app::StageContext& ctx);

}  // namespace semexp::stages
