#pragma once

// The report's interactive map viewer page (viewer/index.html, schemas/viewer.md): three.js and
// the viewer script beside it, one data script per run loaded by script tags, so the page opens
// from disk without a server.

#include <string>
#include <vector>

namespace semexp::report {

struct ViewerRun {
  std::string id;       // file-name part: CONFIG_seedN
  std::string label;    // "svoi, seed 1"
  std::string map;      // data/ID_map.js, relative to the viewer directory
  std::string history;  // data/ID_history.js, loaded on the first click
};

std::string ViewerIndex(const std::string& title, const std::vector<ViewerRun>& runs);

}  // namespace semexp::report
