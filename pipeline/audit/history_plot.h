#pragma once

#include <string>
#include <vector>

#include "pipeline/audit/voxel.h"
#include "pipeline/plot/plot.h"

namespace semexp::audit {

// Whether update i changes the fused class (a flip, flips.h): both it and the previous update of
// the same fuse run are labelled and differ.
bool IsFlip(const std::vector<Observation>& history, size_t i);

// One voxel's history as a plot named `name` (its five files: plot.h), x = the update's number
// (1 = the first frame that observed the voxel): the fused confidence as a line, each observation's
// confidence as a diamond (lines only: two half-diamond series), a dashed vertical line at every
// flip; the title names the voxel and the sequence of fused classes.
plot::Plot HistoryPlot(const std::string& name, const std::string& voxel,
                       const std::vector<Observation>& history,
                       const std::vector<std::string>& fused_names);

}  // namespace semexp::audit
