#include "pipeline/stages/viewer_data.h"

#include <openssl/evp.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cmath>
#include <map>
#include <unordered_map>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"
#include "pipeline/db/voxel_updates.h"
#include "pipeline/metrics/ground_truth.h"
#include "pipeline/render/scene.h"
#include "pipeline/stages/run_map_states.h"
#include "pipeline/world/world.h"

namespace semexp::stages {
namespace {

// A voxel's state as the viewer draws it: its fused label (class id + 1, 0 = none), confidence in
// 1/20 steps, visits up to 255, occupied or not. Changes below those steps are not events.
struct DrawnState {
  uint8_t label = 0;
  uint8_t confidence = 0;  // round(confidence x 20)
  uint8_t visits = 0;
  uint8_t occupied = 0;
  bool operator==(const DrawnState&) const = default;
};

uint64_t Pack(unsigned x, unsigned y, unsigned z) {
  return (static_cast<uint64_t>(x) << 32) | (static_cast<uint64_t>(y) << 16) | z;
}

// The occupied voxels of `tree` (pruned leaves expanded into their voxels) and their states.
std::map<uint64_t, DrawnState> OccupiedStates(const map::SemanticOcTree& tree) {
  std::map<uint64_t, DrawnState> out;  // ordered: voxels are numbered in key order
  const unsigned max_depth = tree.getTreeDepth();
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    DrawnState s;
    s.label = it->label;
    s.confidence = static_cast<uint8_t>(std::lround(std::clamp(it->confidence, 0.0F, 1.0F) * 20));
    s.visits = static_cast<uint8_t>(std::min<unsigned>(it->visits, 255));
    s.occupied = 1;
    const octomap::OcTreeKey k = it.getKey();
    const unsigned side = 1U << (max_depth - it.getDepth());
    const unsigned base[3] = {k[0] & ~(side - 1), k[1] & ~(side - 1), k[2] & ~(side - 1)};
    for (unsigned x = 0; x < side; ++x) {
      for (unsigned y = 0; y < side; ++y) {
        for (unsigned z = 0; z < side; ++z) out[Pack(base[0] + x, base[1] + y, base[2] + z)] = s;
      }
    }
  }
  return out;
}

std::string Base64(const void* data, size_t bytes) {
  std::string out(4 * ((bytes + 2) / 3), '\0');
  const int n = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(out.data()),
                                static_cast<const unsigned char*>(data), static_cast<int>(bytes));
  out.resize(static_cast<size_t>(n));
  return out;
}
// A JavaScript string literal of the array's bytes in base64 (little-endian, as typed arrays).
template <typename T>
std::string Base64(const std::vector<T>& v) {
  std::string out = "\"";
  out += Base64(v.data(), v.size() * sizeof(T));
  out += '"';
  return out;
}

std::string JsString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) out += c;
  }
  return out + "\"";
}

// Per voxel the ground truth's classes (class id + 1) of the objects it is a surface voxel of, up
// to two (0 = none): a labelled voxel is right when its class is one of them.
std::vector<uint8_t> TruthLabels(const std::vector<uint64_t>& keys, const world::World& world,
                                 double resolution) {
  const metrics::GroundTruth gt = metrics::BuildGroundTruth(world, resolution);
  std::vector<uint8_t> out(2 * keys.size(), 0);
  for (size_t v = 0; v < keys.size(); ++v) {
    int64_t key[3] = {static_cast<int64_t>(keys[v] >> 32), static_cast<int64_t>((keys[v] >> 16) & 0xffff),
                      static_cast<int64_t>(keys[v] & 0xffff)};
    bool inside = true;
    for (int a = 0; a < 3; ++a) {
      inside = inside && key[a] >= gt.grid.first[a] && key[a] < gt.grid.first[a] + gt.grid.count[a];
    }
    if (!inside) continue;
    const uint64_t i = static_cast<uint64_t>(
        ((key[0] - gt.grid.first[0]) * gt.grid.count[1] + (key[1] - gt.grid.first[1])) *
            gt.grid.count[2] +
        (key[2] - gt.grid.first[2]));
    size_t n = 0;
    for (uint32_t o : gt.SurfaceObjects(i)) {
      const auto label = static_cast<uint8_t>(world.objects[o].class_id + 1);
      if (n < 2 && (n == 0 || out[2 * v] != label)) out[2 * v + n++] = label;
    }
  }
  return out;
}

}  // namespace

namespace {

// Every voxel the map held occupied after some iteration and its drawn state's changes.
struct StateEvents {
  double resolution = 0;
  std::unordered_map<uint64_t, uint32_t> index;  // packed key → voxel
  std::vector<uint64_t> keys;                    // per voxel
  std::vector<uint32_t> voxel;                   // per event
  std::vector<uint16_t> iteration;
  std::vector<uint8_t> state;  // 4 per event
};

// Adds iteration `it`'s changes: `now` against each voxel's last drawn state.
void AddChanges(int it, const std::map<uint64_t, DrawnState>& now, StateEvents& e,
                std::vector<DrawnState>& last) {
  std::vector<uint8_t> touched(e.keys.size(), 0);
  std::vector<std::pair<uint32_t, DrawnState>> changed;
  for (const auto& [key, state] : now) {
    auto [found, added] = e.index.try_emplace(key, static_cast<uint32_t>(e.keys.size()));
    if (added) {
      e.keys.push_back(key);
      last.emplace_back();
      touched.push_back(0);
    }
    touched[found->second] = 1;
    if (!(last[found->second] == state)) changed.emplace_back(found->second, state);
  }
  for (uint32_t v = 0; v < e.keys.size(); ++v) {
    if (touched[v] == 0 && last[v].occupied != 0) changed.emplace_back(v, DrawnState{});
  }
  std::sort(changed.begin(), changed.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [v, state] : changed) {
    last[v] = state;
    e.voxel.push_back(v);
    e.iteration.push_back(static_cast<uint16_t>(std::clamp(it, 0, 65535)));
    e.state.insert(e.state.end(), {state.label, state.confidence, state.visits, state.occupied});
  }
}

// The map after each iteration from the map-state log, diffed against the one before.
StateEvents CollectEvents(const fs::path& run_dir, const io::Flight& flight) {
  RunMapStates states(run_dir, flight);
  StateEvents e;
  e.resolution = states.tree().getResolution();
  std::vector<DrawnState> last;
  states.ForEachIteration([&](int iteration, const map::SemanticOcTree& tree) {
    AddChanges(iteration, OccupiedStates(tree), e, last);
  });
  states.RequireEnd();
  return e;
}

// The label history of the events' voxels (rows of 8 bytes, schemas/viewer.md) and each voxel's
// first row.
struct HistoryRows {
  std::vector<uint32_t> begin;
  std::vector<uint8_t> rows;
  size_t count() const { return rows.size() / 8; }
};

uint8_t Probability(std::optional<double> x) {
  return static_cast<uint8_t>(x ? std::lround(std::clamp(*x, 0.0, 1.0) * 254) + 1 : 0);
}
uint8_t Label(std::optional<int> c) {
  return static_cast<uint8_t>(c && *c >= 0 && *c < 255 ? *c + 1 : 0);
}

HistoryRows CollectHistory(db::Database& database, const io::Flight& flight,
                           const StateEvents& e) {
  std::unordered_map<std::string, uint32_t> frame_of;
  for (size_t f = 0; f < flight.frames.size(); ++f) {
    frame_of[flight.frames[f].timestamp] = static_cast<uint32_t>(f);
  }
  std::vector<uint32_t> rows_of(e.keys.size(), 0);
  std::vector<std::pair<uint32_t, std::array<uint8_t, 8>>> rows;
  db::ScanVoxelHistory(database, [&](const db::HistoryScanRow& r) {
    const auto v = e.index.find(Pack(static_cast<unsigned>(r.update.key.x),
                                     static_cast<unsigned>(r.update.key.y),
                                     static_cast<unsigned>(r.update.key.z)));
    const auto f = frame_of.find(r.frame);
    if (v == e.index.end() || f == frame_of.end()) return;
    rows.emplace_back(v->second, std::array<uint8_t, 8>{
        static_cast<uint8_t>(f->second & 0xff), static_cast<uint8_t>(f->second >> 8),
        Label(r.update.observed_class), Probability(r.update.observed_conf),
        Label(r.update.fused_class), Probability(r.update.fused_conf),
        static_cast<uint8_t>(std::min(r.update.visits, 255)), Probability(r.update.occupancy)});
    ++rows_of[v->second];
  });
  // Rows come in key order; voxels are numbered in first-occupied order: sort by voxel, stably.
  std::stable_sort(rows.begin(), rows.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  HistoryRows out;
  out.begin.assign(e.keys.size() + 1, 0);
  for (size_t v = 0; v < e.keys.size(); ++v) out.begin[v + 1] = out.begin[v] + rows_of[v];
  out.rows.reserve(8 * rows.size());
  for (const auto& [v, row] : rows) out.rows.insert(out.rows.end(), row.begin(), row.end());
  return out;
}

// "[[label,name,colour],...]" of the label set.
std::string ClassesJs(const LabelSet& labels) {
  std::string js = "[";
  for (const LabelClass& c : labels.classes()) {
    js += js.size() > 1 ? ",[" : "[";
    js += std::to_string(c.id + 1);
    js += ",";
    js += JsString(c.name);
    js += ",";
    js += JsString(RgbHex(c.color));
    js += "]";
  }
  return js + "]";
}

std::string MapScript(const StateEvents& e, const io::Flight& flight, const LabelSet& labels,
                      const world::World* world) {
  std::vector<uint16_t> voxel_keys;
  for (uint64_t k : e.keys) {
    voxel_keys.insert(voxel_keys.end(), {static_cast<uint16_t>(k >> 32),
                                         static_cast<uint16_t>((k >> 16) & 0xffff),
                                         static_cast<uint16_t>(k & 0xffff)});
  }
  std::vector<float> positions;
  std::vector<uint16_t> frame_iterations;
  for (const io::FlightFrame& f : flight.frames) {
    const Eigen::Vector3d p = f.T_W_C.translation();
    positions.insert(positions.end(), {static_cast<float>(p.x()), static_cast<float>(p.y()),
                                       static_cast<float>(p.z())});
    frame_iterations.push_back(static_cast<uint16_t>(std::clamp(f.iteration, 0, 65535)));
  }
  // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string&&.
  std::string js = "semexpViewer.map({format:\"semexp-viewer/1\",resolution:";
  js += std::to_string(e.resolution);
  js += ",classes:";
  js += ClassesJs(labels);
  js += ",unlabelled:";
  js += JsString(RgbHex(render::kUnlabelledColor));
  const std::pair<const char*, std::string> arrays[] = {
      {",voxels:", Base64(voxel_keys)},        {",events:{voxel:", Base64(e.voxel)},
      {",iteration:", Base64(e.iteration)},    {",state:", Base64(e.state)},
      {"},frames:{position:", Base64(positions)}, {",iteration:", Base64(frame_iterations)}};
  for (const auto& [name, data] : arrays) {
    js += name;
    js += data;
  }
  js += "}";
  if (world != nullptr) {
    js += ",truth:";
    js += Base64(TruthLabels(e.keys, *world, e.resolution));
  }
  return js + "});\n";
}

}  // namespace

ViewerDataSizes WriteViewerData(const fs::path& run_dir, const io::Flight& flight,
                                const LabelSet& labels, const world::World* world,
                                db::Database& database, const fs::path& dir) {
  const StateEvents events = CollectEvents(run_dir, flight);
  const HistoryRows history = CollectHistory(database, flight, events);
  const std::string map_js = MapScript(events, flight, labels, world);
  std::string history_js = "semexpViewer.history({begin:";
  history_js += Base64(history.begin);
  history_js += ",rows:";
  history_js += Base64(history.rows);
  history_js += "});\n";
  WriteFileAtomic(dir / "viewer_map.js", map_js);
  WriteFileAtomic(dir / "viewer_history.js", history_js);
  return {events.keys.size(), events.voxel.size(), history.count(), map_js.size(),
          history_js.size()};
}

}  // namespace semexp::stages
