#include "pipeline/audit/history.h"

#include <nlohmann/json.hpp>

#include <vector>

#include "pipeline/app/recorded_options.h"
#include "pipeline/audit/text.h"
#include "pipeline/core/error.h"
#include "pipeline/db/frames.h"
#include "pipeline/db/stage_runs.h"
#include "pipeline/db/voxel_updates.h"
#include "pipeline/io/run_layout.h"
#include "pipeline/stages/map_record.h"

namespace semexp::audit {

std::map<int64_t, std::string> FuseModes(db::Database& database) {
  std::map<int64_t, std::string> modes;
  for (const char* stage : {"fuse", "explore"}) {  // explore's with --publish-map
    for (const db::RecordedRun& run : db::RunsOf(database, stage)) {
      std::string mode = "unknown";
      const nlohmann::json options = nlohmann::json::parse(run.options_json, nullptr, false);
      if (options.is_object() && options.contains("fusion") && options["fusion"].is_string()) {
        mode = options["fusion"].get<std::string>();
      }
      // explore --map-fusion max|bayes published a map of that fusion, not the loop's.
      if (options.is_object() && options.contains("map-fusion") &&
          options["map-fusion"].is_string() && options["map-fusion"] != "loop") {
        mode = options["map-fusion"].get<std::string>();
      }
      modes[run.id] = mode;
    }
  }
  return modes;
}

RunHistory RunHistory::Open(db::Database& database, const fs::path& run_dir) {
  const io::RunLayout run(run_dir);
  const std::string db_file = run.db().string();
  const std::optional<stages::MapRecord> fused = stages::RecordedMap(database, run_dir);
  if (!fused) {
    const bool clouds = fs::is_directory(run.clouds());
    throw Error(db_file, "voxel_updates",
                std::string("no voxel history: the run was never fused (run ") +
                    (clouds ? "semexp-fuse" : "semexp-segment, semexp-annotate, then semexp-fuse") +
                    " first)");
  }
  const std::string stage = "semexp-" + fused->stage;
  Require(fused->published.history, db_file, "voxel_updates",
          "no voxel history: the last " + stage + " ran with --history false (rerun " + stage +
              " --history true)");
  Require(db::HasVoxelUpdates(database), db_file, "voxel_updates",
          "empty: the last " + stage +
              " recorded no labelled voxel (its frames carry no labels: run semexp-segment with a "
              "backend other than none, then semexp-annotate and semexp-fuse)");
  io::Flight flight = io::ReadFlight(run.flight());
  LabelSet labels = LabelSet::LoadNamed(flight.label_set);
  return {database, run_dir, fused->integrator.resolution, std::move(labels), std::move(flight)};
}

RunHistory::RunHistory(db::Database& database, fs::path run_dir, double resolution, LabelSet labels,
                       io::Flight flight)
    : db_(&database),
      run_dir_(std::move(run_dir)),
      grid_(resolution),
      labels_(std::move(labels)),
      flight_(std::move(flight)),
      fuse_modes_(FuseModes(database)) {
  for (size_t i = 0; i < flight_.frames.size(); ++i) frame_index_[flight_.frames[i].timestamp] = i;
}

std::string RunHistory::FusionOf(int64_t stage_run_id) const {
  const auto found = fuse_modes_.find(stage_run_id);
  return found == fuse_modes_.end() ? "unknown" : found->second;
}

std::string RunHistory::ClassName(std::optional<int> id) const {
  if (!id) return "";
  return labels_.Contains(*id) ? labels_.at(*id).name : std::to_string(*id);
}

int RunHistory::ClassId(const std::string& name, const std::string& option) const {
  if (const std::optional<int> id = labels_.Find(name)) return *id;
  std::vector<std::string> names;
  for (const LabelClass& c : labels_.classes()) names.push_back(c.name);
  throw UsageError(option, "unknown class '" + name + "' in label set " + labels_.name() +
                               " (closest: " + ClosestNames(names, name) + ")");
}

std::optional<Eigen::Vector3d> RunHistory::FlightCamera(const std::string& timestamp) const {
  const auto found = frame_index_.find(timestamp);
  if (found == frame_index_.end()) return std::nullopt;
  return flight_.frames[found->second].T_W_C.translation();
}

std::optional<Eigen::Vector3d> RunHistory::Camera(const std::string& timestamp) const {
  if (const std::optional<db::Position> p = db::FrameCamera(*db_, timestamp)) {
    return Eigen::Vector3d(p->x, p->y, p->z);
  }
  return FlightCamera(timestamp);
}

size_t RunHistory::FrameIndex(const std::string& timestamp) const {
  const auto found = frame_index_.find(timestamp);
  return found == frame_index_.end() ? flight_.frames.size() : found->second;
}

}  // namespace semexp::audit
