#include "pipeline/stages/fused_map.h"


#include "pipeline/app/stage.h"
#include "pipeline/core/error.h"
#include "pipeline/db/voxel_updates.h"
#include "pipeline/io/map_io.h"
#include "pipeline/io/run_layout.h"

namespace semexp::stages {
namespace {

// One frame's semantic updates as voxel_updates rows (classes are ids: label - 1).
std::vector<db::VoxelUpdateRow> HistoryRows(const std::vector<map::VoxelUpdate>& updates) {
  std::vector<db::VoxelUpdateRow> rows;
  rows.reserve(updates.size());
  for (const map::VoxelUpdate& u : updates) {
    db::VoxelUpdateRow row;
    row.key = {static_cast<int>(u.key[0]), static_cast<int>(u.key[1]), static_cast<int>(u.key[2])};
    row.observed_class = u.observed_label - 1;
    row.observed_conf = static_cast<double>(u.observed_confidence);
    row.fused_class = u.fused_label - 1;
    row.fused_conf = static_cast<double>(u.fused_confidence);
    row.visits = static_cast<int>(u.visits);
    row.occupancy = static_cast<double>(u.occupancy);
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

FusedMapPublisher::FusedMapPublisher(map::SemanticOcTree& tree,
                                     const map::IntegratorOptions& integrator,
                                     const FusedMapOptions& options, app::StageContext& ctx)
    : tree_(tree),
      options_(options),
      ctx_(ctx),
      staging_(io::RunLayout(ctx.run_dir).map().dir()),
      staged_(staging_.path()),
      log_(staged_.changes_log(), io::MapLogHeader::From(integrator)) {
  EnsureWritableDir(staged_.snapshots());
}

FusedMapPublisher::~FusedMapPublisher() {
  if (committed_ || !options_.history) return;
  try {  // a previous history is replaced only when this stage succeeds
    db::DeleteVoxelUpdatesOf(*ctx_.db, ctx_.run->id());
  } catch (...) {  // the stage is failing already; its run row says so
  }
}

const std::vector<map::NodeChange>& FusedMapPublisher::Fuse(map::Integrator& integrator,
                                                            const cloud::AnnotatedCloud& cloud,
                                                            uint32_t index,
                                                            const io::FlightFrame& frame,
                                                            const std::optional<fs::path>& cloud_file) {
  if (iteration_ && *iteration_ != frame.iteration && *iteration_ % options_.snapshot_every == 0) {
    Snapshot(*iteration_);
  }
  iteration_ = frame.iteration;
  updates_.clear();
  changes_.clear();
  try {
    integrator.Integrate(cloud, options_.history ? &updates_ : nullptr, &changes_);
  } catch (const Error& e) {
    if (!cloud_file) throw;
    throw Error(cloud_file->string(), e.field(), e.message());
  }
  log_.Write(index, frame.timestamp, frame.iteration, changes_);
  if (options_.history) {
    db::InsertVoxelUpdates(*ctx_.db, ctx_.run->id(), frame.timestamp, frame.iteration,
                           HistoryRows(updates_));
  }
  return changes_;
}

void FusedMapPublisher::Snapshot(int iteration) {
  io::WriteSemanticTree(tree_, staged_.snapshot(iteration));
}

void FusedMapPublisher::Commit(const LabelSet& labels,
                               const std::optional<fs::path>& explore_final) {
  if (iteration_) Snapshot(*iteration_);
  log_.Finish();
  io::WriteSemanticTree(tree_, staged_.map_ot());
  io::WriteOccupancyBinary(tree_, staged_.map_bt());
  io::WriteClassColorTree(tree_, labels, staged_.map_color_ot());
  if (explore_final && fs::exists(*explore_final)) {
    fs::copy_file(*explore_final, staged_.explore_final_ot());
  }
  staging_.Commit();
  const io::MapLayout published(staging_.target());
  for (const fs::path& file : {published.map_ot(), published.map_bt(), published.map_color_ot(),
                               published.changes_log()}) {
    ctx_.run->AddArtifact(db::Role::kOut, file);
  }
  ctx_.run->AddOutputsUnder(published.snapshots());
  db::DeleteVoxelUpdatesExcept(*ctx_.db, ctx_.run->id());
  committed_ = true;
}

}  // namespace semexp::stages
