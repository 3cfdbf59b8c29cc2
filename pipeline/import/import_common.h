#pragma once

// What the TUM and 3DMatch importers (and later the bag importer) share: writing the flight into
// a staging directory with source PNGs copied byte for byte when they already have the flight's
// pixel format, and publishing + recording it.

#include <filesystem>
#include <memory>
#include <string>

#include "pipeline/core/camera.h"
#include "pipeline/core/fs.h"
#include "pipeline/io/flight.h"

namespace semexp::app {
struct StageContext;
}

namespace semexp::import {

namespace fs = std::filesystem;

// The 8-bit RGB or 16-bit gray pixel format of a flight's PNGs, read from the PNG header only.
bool IsPng8Rgb(const fs::path& path);
bool IsPng16Gray(const fs::path& path);

// Writes RUN/flight atomically: frames go to RUN/.flight.tmp-<pid>, Commit() renames it into
// place, records frames and artifacts in run.db. Destroying it uncommitted leaves no flight.
class FlightImport {
 public:
  FlightImport(app::StageContext& ctx, const PinholeCamera& camera);

  // Decodes both images (checking format and size against the camera; bad input throws Error
  // naming the source file) and adds the frame. The source files are recorded as inputs.
  void AddFrame(const io::FlightFrame& frame, const fs::path& rgb_src, const fs::path& depth_src);
  size_t size() const { return frames_; }
  // Publishes the flight, records frames and outputs, logs a summary line.
  void Commit();

 private:
  app::StageContext& ctx_;
  PinholeCamera camera_;
  StagingDir staging_;
  io::FlightWriter writer_;
  size_t frames_ = 0;
};

}  // namespace semexp::import
