#pragma once

// Where everything of a run directory is (docs/architecture.md, "The run directory"). A layout
// only names paths: it creates, checks and reads nothing. Rooted at an empty path it gives the
// names relative to the run directory (as run.db's artifacts store them); the directory layouts
// rooted at a staging directory name what a stage writes into it before publishing.

#include <filesystem>
#include <optional>
#include <string>
#include <utility>

namespace semexp::io {

namespace fs = std::filesystem;

// RUN/map/: the maps of semexp-fuse and explore's loop map, the snapshots and the map-state log.
class MapLayout {
 public:
  explicit MapLayout(fs::path dir) : dir_(std::move(dir)) {}
  const fs::path& dir() const { return dir_; }
  fs::path map_ot() const { return dir_ / "map.ot"; }              // the semantic OctoMap
  fs::path map_bt() const { return dir_ / "map.bt"; }              // occupancy only
  fs::path map_color_ot() const { return dir_ / "map_color.ot"; }  // coloured by class
  fs::path explore_final_ot() const { return dir_ / "explore_final.ot"; }  // explore's loop map
  fs::path changes_log() const { return dir_ / "changes.log"; }    // schemas/map_log.md
  fs::path snapshots() const { return dir_ / "snapshots"; }
  fs::path snapshot(int iteration) const { return snapshots() / SnapshotName(iteration); }

  // A snapshot's file name: iter_NNNN.ot (at least four digits).
  static std::string SnapshotName(int iteration);
  // The iteration of a snapshot file name, nullopt for any other name (exactly iter_DDDD.ot).
  static std::optional<int> SnapshotIteration(const std::string& name);

 private:
  fs::path dir_;
};

// RUN/metrics/: semexp-metrics' CSVs (the same numbers as run.db's metrics tables).
class MetricsLayout {
 public:
  explicit MetricsLayout(fs::path dir) : dir_(std::move(dir)) {}
  const fs::path& dir() const { return dir_; }
  fs::path iterations_csv() const { return dir_ / "iterations.csv"; }
  fs::path classes_csv() const { return dir_ / "classes.csv"; }
  fs::path objects_csv() const { return dir_ / "objects.csv"; }

 private:
  fs::path dir_;
};

// RUN/figures/ (and a report's figures/): rendered maps; plots/ holds the per-run plots.
class FiguresLayout {
 public:
  explicit FiguresLayout(fs::path dir) : dir_(std::move(dir)) {}
  const fs::path& dir() const { return dir_; }
  fs::path plots() const { return dir_ / "plots"; }

 private:
  fs::path dir_;
};

// A run directory.
class RunLayout {
 public:
  // The run database's file name (semexp-report keeps its own database elsewhere).
  static constexpr const char* kDbFile = "run.db";

  explicit RunLayout(fs::path dir) : dir_(std::move(dir)) {}
  const fs::path& dir() const { return dir_; }

  fs::path db() const { return dir_ / kDbFile; }
  fs::path world() const { return dir_ / "world.json"; }    // explore's copy of its world
  fs::path flight() const { return dir_ / "flight"; }       // TUM RGB-D layout (io/flight.h)
  fs::path flight_yaml() const { return flight() / "flight.yaml"; }
  fs::path segmentation() const { return dir_ / "segmentation"; }
  fs::path clouds() const { return dir_ / "clouds"; }
  fs::path cloud(const std::string& timestamp) const { return clouds() / (timestamp + ".pcd"); }
  MapLayout map() const { return MapLayout(dir_ / "map"); }
  MetricsLayout metrics() const { return MetricsLayout(dir_ / "metrics"); }
  FiguresLayout figures() const { return FiguresLayout(dir_ / "figures"); }

 private:
  fs::path dir_;
};

}  // namespace semexp::io
