#include "pipeline/stages/audit.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <vector>

#include "pipeline/app/stage.h"
#include "pipeline/core/error.h"
#include "pipeline/io/run_layout.h"

namespace semexp::stages {

using namespace semexp::audit;

namespace {

// "a,b,c" → three fields, or nullopt for any other count.
std::optional<std::vector<std::string>> SplitTriple(const std::string& text) {
  std::vector<std::string> fields(1);
  for (char c : text) {
    if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  if (fields.size() != 3) return std::nullopt;
  return fields;
}

template <typename T>
bool ParseNumber(const std::string& field, T& value) {
  const char* end = field.data() + field.size();
  const auto r = std::from_chars(field.data(), end, value);
  return !field.empty() && r.ec == std::errc() && r.ptr == end;
}

Eigen::Vector3d ParsePoint(const std::string& text, const std::string& option) {
  const auto fields = SplitTriple(text);
  Eigen::Vector3d p;
  for (int a = 0; fields && a < 3; ++a) {
    if (!ParseNumber((*fields)[static_cast<size_t>(a)], p[a]) || !std::isfinite(p[a])) {
      throw UsageError(option, "expected X,Y,Z in metres (three numbers), got '" + text + "'");
    }
  }
  if (!fields) {
    throw UsageError(option, "expected X,Y,Z in metres (three numbers), got '" + text + "'");
  }
  return p;
}

VoxelKey ParseKey(const std::string& text, const std::string& option) {
  const auto fields = SplitTriple(text);
  int k[3] = {-1, -1, -1};
  for (int a = 0; fields && a < 3; ++a) {
    if (!ParseNumber((*fields)[static_cast<size_t>(a)], k[a])) k[a] = -1;
  }
  for (int v : k) {
    if (!fields || v < 0 || v > 65535) {
      throw UsageError(option, "expected KX,KY,KZ (three integers 0..65535), got '" + text + "'");
    }
  }
  return {k[0], k[1], k[2]};
}

void CheckThresholds(const metrics::Thresholds& t) {
  if (!(t.confidence >= 0 && t.confidence <= 1)) {
    throw UsageError("--confidence-threshold", "expected a value in [0, 1]");
  }
  if (t.visits < 1) throw UsageError("--visits-threshold", "expected >= 1");
}

}  // namespace

void VoxelOptions::Check() {
  if (at.empty() == key.empty()) throw UsageError("--at", "give exactly one of --at and --key");
  if (!at.empty()) point = ParsePoint(at, "--at");
  if (!key.empty()) voxel = ParseKey(key, "--key");
  output = ParseFormat(format, "--format");
  if (!plot.empty()) {
    const std::filesystem::path file(plot);
    const std::string ext = file.extension().string();
    if (ext != ".png" && ext != ".svg") {
      throw UsageError("--plot", "expected FILE.png or FILE.svg, got '" + plot + "'");
    }
    const std::string stem = file.stem().string();
    const bool valid = !stem.empty() && stem.find_first_not_of(
                                            "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                            "0123456789_-") == std::string::npos;
    if (!valid) {
      throw UsageError("--plot", "the file name before ." + ext.substr(1) +
                                     " must be [A-Za-z0-9_-]+ (it names the five plot files), "
                                     "got '" +
                                     stem + "'");
    }
  }
}

void FlipsOptions::Check() {
  if (top < 1) throw UsageError("--top", "expected >= 1");
  output = ParseFormat(format, "--format");
}

void ObjectOptions::Check() {
  if (name.empty() == class_name.empty()) {
    throw UsageError("NAME", "give exactly one of an object NAME and --class C");
  }
  CheckThresholds(thresholds);
  if (top_frames < 1) throw UsageError("--top-frames", "expected >= 1");
  output = ParseFormat(format, "--format");
  if (output == Format::kCsv) throw UsageError("--format", "object prints table or json");
}

AuditCommands::AuditCommands(CLI::App& cli) {
  voxel_cmd_ = cli.add_subcommand(
      "voxel", "Every recorded update of one voxel, in frame order (schemas/audit.md)");
  voxel_cmd_->add_option("--at", voxel_.at, "A point in the voxel: X,Y,Z in metres (world)");
  voxel_cmd_->add_option("--key", voxel_.key, "The voxel's OctoMap key: KX,KY,KZ");
  voxel_cmd_->add_option("--world", voxel_.world,
                         "Ground-truth world JSON (default RUN/world.json if present)");
  voxel_cmd_->add_option("--format", voxel_.format, "table | csv | json");
  voxel_cmd_->add_option("--plot", voxel_.plot,
                         "Also plot the history: FILE.png|.svg (writes FILE's stem .png .svg .pdf "
                         ".dat .gp into FILE's directory)");

  flips_cmd_ =
      cli.add_subcommand("flips",
                         "Voxels ranked by how often their fused class changed, with per-class and "
                         "per-fusion-mode summaries");
  flips_cmd_->add_option("--class", flips_.class_name,
                         "Only voxels fused to this class at some update");
  flips_cmd_->add_option("--top", flips_.top, "How many flipped voxels to list");
  flips_cmd_->add_option("--format", flips_.format, "table | csv (the ranking only) | json");

  object_cmd_ = cli.add_subcommand(
      "object", "Final fused states of one ground-truth object's surface voxels (or a class's)");
  object_cmd_->add_option("name", object_.name, "World object name (see the world file)");
  object_cmd_->add_option("--class", object_.class_name, "Every object of this class instead");
  object_cmd_->add_option("--world", object_.world,
                          "Ground-truth world JSON (default RUN/world.json)");
  object_cmd_->add_option("--confidence-threshold", object_.thresholds.confidence,
                          "Sufficiently labelled at or above this confidence");
  object_cmd_->add_option("--visits-threshold", object_.thresholds.visits,
                          "... or when observed in at least this many frames");
  object_cmd_->add_option("--top-frames", object_.top_frames,
                          "How many frames to list by observations");
  object_cmd_->add_option("--format", object_.format, "table | json");

  cli.require_subcommand(1, 1);
}

void AuditCommands::Check(const std::string& run_dir) {
  const std::filesystem::path db = io::RunLayout(run_dir).db();
  if (!std::filesystem::is_regular_file(db)) {
    throw UsageError("--run", db.string() + " not found: not a run directory");
  }
  if (voxel_cmd_->parsed()) voxel_.Check();
  if (flips_cmd_->parsed()) flips_.Check();
  if (object_cmd_->parsed()) object_.Check();
}

void AuditCommands::Run(app::StageContext& ctx, std::ostream& out) {
  std::string text;
  if (voxel_cmd_->parsed()) text = RunVoxel(voxel_, ctx);
  if (flips_cmd_->parsed()) text = RunFlips(flips_, ctx);
  if (object_cmd_->parsed()) text = RunObject(object_, ctx);
  out << text << std::flush;
}

}  // namespace semexp::stages
