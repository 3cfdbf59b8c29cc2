#pragma once

#include <string>
#include <utility>
#include <vector>

#include "pipeline/cloud/cloud.h"
#include "pipeline/io/pcd.h"

namespace semexp::app {
struct StageContext;
}

namespace semexp::stages {

// Options of semexp-annotate. Ranges come from the flight's camera (flight.yaml min/max_range).
struct AnnotateOptions {
  cloud::AnnotateOptions cloud;  // far points, downsampling
  // DATA of the written PCDs: binary_compressed (disk: ~1/3) or binary.
  io::PcdData pcd_data = io::PcdData::kBinaryCompressed;
  bool keep_segmentation = true;  // false: remove RUN/segmentation once the clouds are published

  // Throws UsageError naming the option (--downsample).
  void Check() const;
};

// The command line's names of --far and --pcd-data.
inline const std::vector<std::pair<std::string, cloud::FarPoints>> kFarPointsNames = {
    {"carve", cloud::FarPoints::kCarve}, {"drop", cloud::FarPoints::kDrop}};
inline const std::vector<std::pair<std::string, io::PcdData>> kPcdDataNames = {
    {"binary_compressed", io::PcdData::kBinaryCompressed}, {"binary", io::PcdData::kBinary}};

// semexp-annotate: reads RUN/flight and RUN/segmentation, writes one annotated cloud per frame to
// RUN/clouds (published as a whole only on success) and records inputs and outputs in run.db.
void RunAnnotate(const AnnotateOptions& options, app::StageContext& ctx);

}  // namespace semexp::stages
