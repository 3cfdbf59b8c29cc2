#include "pipeline/audit/flips.h"

#include <algorithm>

#include "pipeline/audit/history.h"
#include "pipeline/core/error.h"
#include "pipeline/db/voxel_updates.h"

namespace semexp::audit {

namespace {

constexpr int kNone = -1;      // an unlabelled state (fused_class NULL)
constexpr int kClasses = 256;  // labels are one byte (class id + 1): ids 0..254

// Ranking order: more flips, then more updates, then the smaller key (and fuse run).
bool Better(const VoxelFlips& a, const VoxelFlips& b) {
  if (a.flips != b.flips) return a.flips > b.flips;
  if (a.updates != b.updates) return a.updates > b.updates;
  if (a.key != b.key) return a.key < b.key;
  return a.stage_run_id < b.stage_run_id;
}

std::optional<int> ClassOf(int id) { return id == kNone ? std::nullopt : std::optional<int>(id); }

// The streaming state: the voxel being read and everything finished so far. All memory is
// taken up front (the ranking's capacity, the pair table) or grows only with the largest number
// of flips of one voxel, so reading a row never allocates.
class Scan {
 public:
  Scan(db::Database& database, const FlipQuery& query)
      : query_(query),
        modes_by_run_(FuseModes(database)),
        pairs_(static_cast<size_t>(kClasses) * kClasses, 0) {
    ranking_.reserve(query.top);
    voxel_.stage_run_id = -1;  // no voxel yet
  }

  void Row(const VoxelKey& key, int64_t run, int fused) {
    if (run != voxel_.stage_run_id || key != voxel_.key) {
      Finish();
      voxel_ = VoxelFlips{key, run, 0, 0, ClassOf(fused), std::nullopt};
      ever_ = false;
      previous_ = kNone;
      pending_.clear();
    }
    ++voxel_.updates;
    voxel_.last_class = ClassOf(fused);
    ever_ = ever_ || (query_.ever_class && fused == *query_.ever_class);
    if (previous_ != kNone && fused != kNone && fused != previous_) {
      ++voxel_.flips;
      pending_.push_back(previous_ * kClasses + fused);
    }
    previous_ = fused;
  }

  FlipReport Report() {
    Finish();
    FlipReport report;
    report.top = std::move(ranking_);
    std::sort(report.top.begin(), report.top.end(), Better);
    FlipSummary& s = report.summary;
    for (int i = 0; i < kClasses * kClasses; ++i) {
      const int64_t n = pairs_[static_cast<size_t>(i)];
      if (n == 0) continue;
      s.pairs[{i / kClasses, i % kClasses}] = n;
      s.classes[i / kClasses].from += n;
      s.classes[i % kClasses].to += n;
    }
    for (auto& [fusion, mode] : modes_) {
      s.voxels += mode.voxels;
      s.updates += mode.updates;
      s.flipped_voxels += mode.flipped_voxels;
      s.flips += mode.flips;
      s.modes.push_back(std::move(mode));
    }
    return report;
  }

 private:
  void Finish() {
    if (voxel_.updates == 0) return;
    if (query_.ever_class && !ever_) return;
    ModeFlips& mode = ModeOf(voxel_.stage_run_id);
    ++mode.voxels;
    mode.updates += voxel_.updates;
    mode.flipped_voxels += voxel_.flips > 0 ? 1 : 0;
    mode.flips += voxel_.flips;
    for (int pair : pending_) ++pairs_[static_cast<size_t>(pair)];
    if (voxel_.flips == 0 || query_.top == 0) return;
    if (ranking_.size() < query_.top) {
      ranking_.push_back(voxel_);
      std::push_heap(ranking_.begin(), ranking_.end(), Better);  // front: the worst kept
    } else if (Better(voxel_, ranking_.front())) {
      std::pop_heap(ranking_.begin(), ranking_.end(), Better);
      ranking_.back() = voxel_;
      std::push_heap(ranking_.begin(), ranking_.end(), Better);
    }
  }

  ModeFlips& ModeOf(int64_t run) {
    if (run != cached_run_) {
      const auto found = modes_by_run_.find(run);
      const std::string fusion = found == modes_by_run_.end() ? "unknown" : found->second;
      cached_mode_ = &modes_[fusion];
      cached_mode_->fusion = fusion;
      auto& runs = cached_mode_->stage_runs;
      if (std::find(runs.begin(), runs.end(), run) == runs.end()) {
        runs.insert(std::upper_bound(runs.begin(), runs.end(), run), run);
      }
      cached_run_ = run;
    }
    return *cached_mode_;
  }

  const FlipQuery& query_;
  std::map<int64_t, std::string> modes_by_run_;
  std::map<std::string, ModeFlips> modes_;  // by fusion name
  int64_t cached_run_ = -1;
  ModeFlips* cached_mode_ = nullptr;
  std::vector<int64_t> pairs_;       // flips by from * kClasses + to
  std::vector<VoxelFlips> ranking_;  // a heap of the best `top` so far
  VoxelFlips voxel_;                 // the voxel being read (updates == 0: none yet)
  bool ever_ = false;                // it was fused to query.ever_class
  int previous_ = kNone;             // its previous fused class
  std::vector<int> pending_;         // its flips, counted once it passes the query
};

}  // namespace

FlipReport ScanFlips(db::Database& database, const FlipQuery& query) {
  Scan scan(database, query);
  db::ScanFusedClasses(database, [&](const db::FusedClassRow& row) {
    const VoxelKey key{row.key.x, row.key.y, row.key.z};
    int fused = kNone;
    if (row.fused_class) {
      const int64_t id = *row.fused_class;
      if (id < 0 || id >= kClasses - 1) {
        throw Error(database.path().string(), "voxel_updates.fused_class",
                    "class id " + std::to_string(id) + " at key " + key.Text() + " outside 0..254");
      }
      fused = static_cast<int>(id);
    }
    scan.Row(key, row.stage_run_id, fused);
  });
  return scan.Report();
}

FlipSummary SummarizeFlips(db::Database& database) {
  return ScanFlips(database, FlipQuery{std::nullopt, 0}).summary;
}

}  // namespace semexp::audit
