#pragma once

#include <string>

#include "pipeline/cloud/cloud.h"
#include "pipeline/io/pcd.h"

namespace semexp::app {
struct StageContext;
}

namespace semexp::stages {

// Options of semexp-annotate. Ranges come from the flight's camera (flight.yaml min/max_range).
struct AnnotateOptions {
  cloud::AnnotateOptions cloud;  // far points, downsampling
  // DATA of the written PCDs: "binary_compressed" (disk: ~1/3) or "binary".
  std::string pcd_data = "binary_compressed";
  bool keep_segmentation = true;  // false: remove RUN/segmentation once the clouds are published

  io::PcdData Data() const {
    return pcd_data == "binary" ? io::PcdData::kBinary : io::PcdData::kBinaryCompressed;
  }
  // Throws UsageError naming the option (--far, --downsample, --pcd-data).
  void Check() const;
};

// semexp-annotate: reads RUN/flight and RUN/segmentation, writes one annotated cloud per frame to
// RUN/clouds (published as a whole only on success) and records inputs and outputs in run.db.
void RunAnnotate(const AnnotateOptions& options, app::StageContext& ctx);

}  // namespace semexp::stages
