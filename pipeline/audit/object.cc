#include "pipeline/audit/object.h"

#include <algorithm>
#include <map>
#include <set>
#include <span>
#include <unordered_map>
#include <vector>

#include "pipeline/db/voxel_updates.h"

namespace semexp::audit {
namespace {

struct FrameCounts {
  int iteration = 0;
  int64_t observations = 0;
  int64_t own_class = 0;
};

// What the selected objects' voxels add up to, before it is sorted into the report.
struct Tally {
  std::map<int, int64_t> finals;  // final class → voxels
  std::map<int, ObjectReport::Confusion> confusions;
  std::set<int> neighbour_classes;  // final classes that belong to a neighbouring object
  std::unordered_map<std::string, FrameCounts> frames;
};

// The classes of the other objects on a surface voxel (`surface`: its objects), not selected and
// not of `own`.
std::set<int> NeighbourClasses(std::span<const uint32_t> surface, const std::vector<bool>& selected,
                               const world::World& world, int own) {
  std::set<int> neighbours;
  for (const uint32_t o : surface) {
    if (!selected[o] && world.objects[o].class_id != own) {
      neighbours.insert(world.objects[o].class_id);
    }
  }
  return neighbours;
}

// One surface voxel's updates (in history order) into the report's counts and the tally.
void TallyVoxel(const std::vector<db::KeyUpdateRow>& rows, int own, const std::set<int>& neighbours,
                const metrics::Thresholds& thresholds, ObjectReport& report, Tally& tally) {
  std::optional<int> last;
  double last_confidence = 0;
  int last_visits = 0;
  std::set<int> ever_confused;
  for (const db::KeyUpdateRow& row : rows) {
    FrameCounts& f = tally.frames[row.frame];
    f.iteration = row.iteration;
    ++f.observations;
    if (row.observed_class && *row.observed_class == own) ++f.own_class;
    last = row.fused_class;
    last_confidence = row.fused_conf.value_or(0);
    last_visits = row.visits;
    if (last && *last != own && !neighbours.contains(*last)) {
      ++tally.confusions[*last].updates;
      ever_confused.insert(*last);
    }
  }
  if (rows.empty()) return;
  ++report.observed;
  report.observations += static_cast<int64_t>(rows.size());
  for (int c : ever_confused) ++tally.confusions[c].ever_voxels;
  if (!last) return;  // never labelled: counted as observed only
  ++tally.finals[*last];
  if (*last == own) {
    ++report.own;
    const bool sufficient =
        last_confidence >= thresholds.confidence || last_visits >= thresholds.visits;
    report.sufficient += sufficient ? 1 : 0;
  } else if (neighbours.contains(*last)) {
    tally.neighbour_classes.insert(*last);
  } else {
    ++tally.confusions[*last].final_voxels;
  }
}

// The final classes (most voxels first) and the confusions (most final, then most ever, first).
void SortClasses(const Tally& tally, int own, ObjectReport& report) {
  for (const auto& [c, n] : tally.finals) {
    const Verdict verdict = c == own                              ? Verdict::kOwn
                            : tally.neighbour_classes.contains(c) ? Verdict::kNeighbour
                                                                  : Verdict::kConfused;
    report.finals.push_back({c, n, verdict});
  }
  std::stable_sort(report.finals.begin(), report.finals.end(),
                   [](const auto& a, const auto& b) { return a.voxels > b.voxels; });
  for (const auto& [c, confusion] : tally.confusions) {
    report.confusions.push_back(confusion);
    report.confusions.back().class_id = c;
  }
  std::stable_sort(report.confusions.begin(), report.confusions.end(),
                   [](const auto& a, const auto& b) {
                     return a.final_voxels != b.final_voxels ? a.final_voxels > b.final_voxels
                                                             : a.ever_voxels > b.ever_voxels;
                   });
}

// The `top_frames` frames with the most observations (ties in flight order), with their cameras.
void TopFrames(const Tally& tally, const RunHistory& history, size_t top_frames,
               ObjectReport& report) {
  for (const auto& [frame, counts] : tally.frames) {
    report.frames.push_back(
        {frame, counts.iteration, std::nullopt, counts.observations, counts.own_class});
  }
  std::sort(report.frames.begin(), report.frames.end(), [&](const auto& a, const auto& b) {
    if (a.observations != b.observations) return a.observations > b.observations;
    const size_t ia = history.FrameIndex(a.frame);
    const size_t ib = history.FrameIndex(b.frame);
    return ia != ib ? ia < ib : a.frame < b.frame;
  });
  if (report.frames.size() > top_frames) report.frames.resize(top_frames);
  for (auto& f : report.frames) f.camera_W = history.Camera(f.frame);
}

}  // namespace

ObjectReport BuildObjectReport(const RunHistory& history, const world::World& world,
                               const metrics::GroundTruth& truth, const ObjectSelection& selection,
                               const metrics::Thresholds& thresholds, size_t top_frames) {
  ObjectReport report;
  report.selection = selection;
  const int own = selection.class_id;
  std::vector<bool> selected(world.objects.size(), false);
  for (size_t o : selection.objects) selected[o] = true;

  Tally tally;
  db::KeyUpdates key_updates(history.db());
  std::vector<db::KeyUpdateRow> rows;
  for (uint64_t i = 0; i < truth.grid.size(); ++i) {
    const std::span<const uint32_t> surface(truth.surface_objects.data() + truth.surface_begin[i],
                                            truth.surface_begin[i + 1] - truth.surface_begin[i]);
    if (std::none_of(surface.begin(), surface.end(), [&](uint32_t o) { return selected[o]; })) {
      continue;
    }
    ++report.surface_voxels;
    key_updates.Read(
        {static_cast<int>(truth.grid.Key(i, 0)), static_cast<int>(truth.grid.Key(i, 1)),
         static_cast<int>(truth.grid.Key(i, 2))},
        rows);
    TallyVoxel(rows, own, NeighbourClasses(surface, selected, world, own), thresholds, report,
               tally);
  }
  SortClasses(tally, own, report);
  TopFrames(tally, history, top_frames, report);
  return report;
}

}  // namespace semexp::audit
