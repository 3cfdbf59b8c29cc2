#pragma once

#include "pipeline/cloud/cloud.h"

namespace semexp::app {
struct StageContext;
}

namespace semexp::cloud {

// semexp-annotate: reads RUN/flight and RUN/segmentation, writes one annotated cloud per frame to
// RUN/clouds (published as a whole only on success) and records inputs and outputs in run.db.
void Annotate(const AnnotateOptions& options, app::StageContext& ctx);

}  // namespace semexp::cloud
