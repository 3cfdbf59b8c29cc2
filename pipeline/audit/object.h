#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/audit/history.h"
#include "pipeline/metrics/ground_truth.h"
#include "pipeline/metrics/map_metrics.h"
#include "pipeline/world/world.h"

namespace semexp::audit {

// What `semexp-audit object` looks at: one world object, or every object of a class.
struct ObjectSelection {
  std::string name;             // the object's name, or "" for a whole class
  int class_id = 0;             // the class its voxels should be fused to
  std::vector<size_t> objects;  // indices into World::objects
};

// How a surface voxel's final fused class relates to the ground truth there.
enum class Verdict {
  kOwn,        // the selection's class
  kNeighbour,  // the class of another object whose surface shares the voxel (not a confusion)
  kConfused,   // any other class
};

// The final fused states of a selection's surface voxels, from their last recorded updates.
struct ObjectReport {
  struct FinalClass {
    int class_id = 0;
    int64_t voxels = 0;
    Verdict verdict = Verdict::kOwn;
  };
  struct Confusion {
    int class_id = 0;
    int64_t final_voxels = 0;  // surface voxels whose final fused class it is
    int64_t ever_voxels = 0;   // ... fused to it at some update
    int64_t updates = 0;       // updates that left a surface voxel fused to it
  };
  struct FrameObservations {
    std::string frame;
    int iteration = 0;
    std::optional<Eigen::Vector3d> camera_W;
    int64_t observations = 0;  // surface voxels of the selection it observed
    int64_t own_class = 0;     // ... as the selection's class
  };

  ObjectSelection selection;
  int64_t surface_voxels = 0;             // in the metrics ground truth at the map's resolution
  int64_t observed = 0;                   // with at least one recorded update
  int64_t observations = 0;               // recorded updates of those
  std::vector<FinalClass> finals;         // by final class, most voxels first
  int64_t own = 0;                        // final class = the selection's
  int64_t sufficient = 0;                 // ... with confidence or visits at the thresholds
  std::vector<Confusion> confusions;      // kConfused classes, most final voxels first
  std::vector<FrameObservations> frames;  // most observations first (ties: frame order)
};

// The selection's surface voxels (union over its objects), each looked up in the key index.
// `top_frames` limits `frames`.
ObjectReport BuildObjectReport(const RunHistory& history, const world::World& world,
                               const metrics::GroundTruth& truth, const ObjectSelection& selection,
                               const metrics::Thresholds& thresholds, size_t top_frames);

}  // namespace semexp::audit
