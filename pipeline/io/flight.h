#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/core/camera.h"
#include "pipeline/core/image.h"
#include "pipeline/core/pose.h"

namespace semexp::io {

namespace fs = std::filesystem;

// One frame of a flight (schemas/flight.md): images share the frame's timestamp.
struct FlightFrame {
  std::string timestamp;  // as in the listings; file stems are "<timestamp>.png"
  double time = 0;        // seconds
  Transform T_W_C = Transform::Identity();
  int iteration = 0;  // from iterations.txt, else the frame index
};

// A flight directory: TUM RGB-D layout + flight.yaml, with optional ground-truth labels and
// instances. Reading validates everything listed (files exist, stamps match and increase, poses
// finite and unit) but loads images only on request.
struct Flight {
  fs::path dir;
  PinholeCamera camera;
  std::string label_set = "ade20k150";
  std::string world;  // optional: the world a synthetic flight was rendered from
  bool has_labels = false;
  bool has_instances = false;
  bool has_iterations = false;
  std::vector<FlightFrame> frames;

  fs::path RgbPath(size_t i) const { return dir / "rgb" / (frames[i].timestamp + ".png"); }
  fs::path DepthPath(size_t i) const { return dir / "depth" / (frames[i].timestamp + ".png"); }
  fs::path LabelPath(size_t i) const { return dir / "labels" / (frames[i].timestamp + ".png"); }
  fs::path InstancePath(size_t i) const {
    return dir / "instances" / (frames[i].timestamp + ".png");
  }
};

// Reads and validates RUN/flight (or any flight dir). Throws Error naming file and field/line.
Flight ReadFlight(const fs::path& dir);

// Image loaders with size checks against the flight's camera.
ImageU8 LoadRgb(const Flight& flight, size_t i);
ImageU16 LoadDepth(const Flight& flight, size_t i);      // raw 16-bit values
ImageU8 LoadLabels(const Flight& flight, size_t i);      // class id + 1, 0 = none
ImageU16 LoadInstances(const Flight& flight, size_t i);  // instance id, 0 = none


// Writes a flight into `dir` (normally a StagingDir path): frames as they come, listings and
// flight.yaml on Finish(). Labels and instances are written when given for every frame.
class FlightWriter {
 public:
  // `header` gives camera, label_set, world and has_iterations (iterations.txt is written when
  // set); its dir and frames are ignored.
  FlightWriter(fs::path dir, const Flight& header);

  void AddFrame(const FlightFrame& frame, const ImageU8& rgb, const ImageU16& depth,
                const ImageU8* labels, const ImageU16* instances);
  void Finish();

 private:
  fs::path dir_;
  Flight flight_;
};

}  // namespace semexp::io
