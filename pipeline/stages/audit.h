#pragma once

// The subcommands of semexp-audit (schemas/audit.md): options, checks and what each prints.

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <optional>
#include <ostream>
#include <string>

#include "pipeline/audit/grid.h"
#include "pipeline/audit/text.h"
#include "pipeline/metrics/map_metrics.h"

namespace semexp::app {
struct StageContext;
}

namespace semexp::stages {

// `voxel`: one voxel's recorded updates.
struct VoxelOptions {
  std::string at;                // --at X,Y,Z: a point in the voxel (m, world frame)
  std::string key;               // --key KX,KY,KZ: the voxel's OctoMap key (0..65535 each)
  std::string world;             // --world: ground truth (default RUN/world.json if present)
  std::string format = "table";  // --format: table | csv | json
  std::string plot;  // --plot FILE.png|.svg: also draw the history; writes FILE's stem .png,
                     // .svg, .pdf, .dat and .gp into FILE's directory

  // Set by Check(): exactly one of them.
  std::optional<Eigen::Vector3d> point;
  std::optional<audit::VoxelKey> voxel;
  audit::Format output = audit::Format::kTable;

  // Parses --at / --key / --format, checks --plot's name; throws UsageError naming the option.
  void Check();
};

// `flips`: voxels ranked by how often their fused class changed.
struct FlipsOptions {
  std::string class_name;        // --class C: only voxels fused to C at some update
  int top = 20;                  // --top N: how many flipped voxels to list
  std::string format = "table";  // --format: table | csv (the ranking only) | json

  audit::Format output = audit::Format::kTable;  // set by Check()
  void Check();
};

// `object`: one ground-truth object's (or class's) surface voxels.
struct ObjectOptions {
  std::string name;                // NAME: a world object's name
  std::string class_name;          // --class C: every object of class C instead
  std::string world;               // --world: ground truth (default RUN/world.json)
  metrics::Thresholds thresholds;  // --confidence-threshold, --visits-threshold (as metrics)
  int top_frames = 10;             // --top-frames N: frames listed by observations
  std::string format = "table";    // --format: table | json

  audit::Format output = audit::Format::kTable;  // set by Check()
  void Check();
};

// The three subcommands on a stage's CLI (exactly one must be given), checked and run.
class AuditCommands {
 public:
  explicit AuditCommands(CLI::App& cli);

  // Checks the given subcommand's options and that `run_dir` holds a run.db (the stage would
  // otherwise create one); throws UsageError.
  void Check(const std::string& run_dir);
  // Prints the answer to `out`, whole or not at all.
  void Run(app::StageContext& ctx, std::ostream& out);

 private:
  VoxelOptions voxel_;
  FlipsOptions flips_;
  ObjectOptions object_;
  CLI::App* voxel_cmd_ = nullptr;
  CLI::App* flips_cmd_ = nullptr;
  CLI::App* object_cmd_ = nullptr;
};

// The text each subcommand prints. Throw Error (exit 1) for what the run lacks and UsageError
// (exit 2) for names it does not know.
std::string RunVoxel(const VoxelOptions& options, app::StageContext& ctx);
std::string RunFlips(const FlipsOptions& options, app::StageContext& ctx);
std::string RunObject(const ObjectOptions& options, app::StageContext& ctx);

}  // namespace semexp::stages
