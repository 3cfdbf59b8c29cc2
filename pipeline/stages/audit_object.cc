// semexp-audit object: a ground-truth object's surface voxels, their final fused states, the
// frames that saw them and the classes they were confused with.
#include <nlohmann/json.hpp>

#include "pipeline/app/stage.h"
#include "pipeline/audit/history.h"
#include "pipeline/audit/object.h"
#include "pipeline/audit/truth.h"
#include "pipeline/core/error.h"
#include "pipeline/io/run_layout.h"
#include "pipeline/stages/audit.h"

namespace semexp::stages {

using namespace semexp::audit;
namespace {

using Json = nlohmann::ordered_json;  // keys in the documented order

constexpr int kMetres = 4;  // decimals of camera positions in JSON

const char* VerdictText(Verdict v) {
  switch (v) {
    case Verdict::kOwn:
      return "own";
    case Verdict::kNeighbour:
      return "neighbour";
    case Verdict::kConfused:
      return "confused";
  }
  return "";
}

std::string Percent(int64_t part, int64_t whole) {
  return whole == 0 ? "-" : FixedText(100.0 * static_cast<double>(part) / whole, 1) + " %";
}

ObjectSelection Select(const ObjectOptions& options, const RunHistory& h,
                       const world::World& world) {
  ObjectSelection s;
  if (!options.name.empty()) {
    for (size_t o = 0; o < world.objects.size(); ++o) {
      if (world.objects[o].name != options.name) continue;
      s.name = options.name;
      s.class_id = world.objects[o].class_id;
      s.objects.push_back(o);
      return s;
    }
    std::vector<std::string> names;
    for (const world::Object& o : world.objects) names.push_back(o.name);
    throw UsageError("NAME", "no object '" + options.name + "' in " + world.file.string() +
                                 " (closest: " + ClosestNames(names, options.name) + ")");
  }
  s.class_id = h.ClassId(options.class_name, "--class");
  std::vector<std::string> classes;
  for (size_t o = 0; o < world.objects.size(); ++o) {
    if (world.objects[o].class_id == s.class_id) s.objects.push_back(o);
    classes.push_back(world.objects[o].class_name);
  }
  if (s.objects.empty()) {
    throw UsageError("--class",
                     "no object of class '" + options.class_name + "' in " + world.file.string() +
                         " (closest: " + ClosestNames(classes, options.class_name) + ")");
  }
  return s;
}

std::string Subject(const RunHistory& h, const world::World& world, const ObjectSelection& s) {
  if (!s.name.empty()) return "object " + s.name + " (class " + h.ClassName(s.class_id) + ")";
  std::string names;
  for (size_t o : s.objects) names += (names.empty() ? "" : ", ") + world.objects[o].name;
  return "class " + h.ClassName(s.class_id) + " (objects " + names + ")";
}

std::string TableText(const RunHistory& h, const world::World& world, const ObjectReport& r,
                      const metrics::Thresholds& t) {
  using A = Table::Align;
  int64_t labelled = 0;  // observed voxels with a final class: the shares' whole
  for (const auto& f : r.finals) labelled += f.voxels;
  std::string text = Subject(h, world, r.selection) + ": " + std::to_string(r.surface_voxels) +
                     " surface voxels at " + FloatText(h.grid().resolution()) + " m; " +
                     std::to_string(r.observed) + " observed (" + std::to_string(r.observations) +
                     " updates), " + std::to_string(r.surface_voxels - r.observed) +
                     " never observed\n";
  text += "fused to " + h.ClassName(r.selection.class_id) + ": " + std::to_string(r.own) +
          " voxels, " + std::to_string(r.sufficient) + " of them sufficiently labelled (" +
          Percent(r.sufficient, r.own) + "; confidence >= " + FloatText(t.confidence) +
          " or visits >= " + std::to_string(t.visits) + ")\n";

  text += "\nfinal fused class of the observed voxels\n";
  Table finals(
      {{"class", A::kLeft}, {"voxels", A::kRight}, {"share", A::kRight}, {"verdict", A::kLeft}});
  for (const auto& f : r.finals) {
    finals.AddRow({h.ClassName(f.class_id), std::to_string(f.voxels), Percent(f.voxels, labelled),
                   VerdictText(f.verdict)});
  }
  text += finals.empty() ? "none\n" : finals.Text();

  text += "\nconfused with (classes other than its own and its neighbours')\n";
  Table confusions({{"class", A::kLeft},
                    {"final_voxels", A::kRight},
                    {"ever_voxels", A::kRight},
                    {"updates", A::kRight}});
  for (const auto& c : r.confusions) {
    confusions.AddRow({h.ClassName(c.class_id), std::to_string(c.final_voxels),
                       std::to_string(c.ever_voxels), std::to_string(c.updates)});
  }
  text += confusions.empty() ? "none\n" : confusions.Text();

  text +=
      "\nframes with the most observations of it (top " + std::to_string(r.frames.size()) + ")\n";
  Table frames({{"frame", A::kLeft},
                {"iteration", A::kRight},
                {"camera_x", A::kRight},
                {"camera_y", A::kRight},
                {"camera_z", A::kRight},
                {"observations", A::kRight},
                {"as_own_class", A::kRight}});
  for (const auto& f : r.frames) {
    auto cam = [&](int a) { return f.camera_W ? FixedText((*f.camera_W)[a], 2) : "-"; };
    frames.AddRow({f.frame, std::to_string(f.iteration), cam(0), cam(1), cam(2),
                   std::to_string(f.observations), std::to_string(f.own_class)});
  }
  text += frames.empty() ? "none\n" : frames.Text();
  return text;
}

std::string JsonText(const RunHistory& h, const world::World& world, const ObjectReport& r,
                     const metrics::Thresholds& t) {
  Json j;
  j["object"] = r.selection.name.empty() ? Json(nullptr) : Json(r.selection.name);
  j["class"] = h.ClassName(r.selection.class_id);
  j["objects"] = Json::array();
  for (size_t o : r.selection.objects) j["objects"].push_back(world.objects[o].name);
  j["resolution"] = FloatValue(h.grid().resolution());
  j["surface_voxels"] = r.surface_voxels;
  j["observed"] = r.observed;
  j["never_observed"] = r.surface_voxels - r.observed;
  j["observations"] = r.observations;
  j["own_class"] = r.own;
  j["sufficiently_labelled"] = r.sufficient;
  j["thresholds"] = {{"confidence", FloatValue(t.confidence)}, {"visits", t.visits}};
  j["final_classes"] = Json::array();
  for (const auto& f : r.finals) {
    j["final_classes"].push_back({{"class", h.ClassName(f.class_id)},
                                  {"voxels", f.voxels},
                                  {"verdict", VerdictText(f.verdict)}});
  }
  j["confused_with"] = Json::array();
  for (const auto& c : r.confusions) {
    j["confused_with"].push_back({{"class", h.ClassName(c.class_id)},
                                  {"final_voxels", c.final_voxels},
                                  {"ever_voxels", c.ever_voxels},
                                  {"updates", c.updates}});
  }
  j["frames"] = Json::array();
  for (const auto& f : r.frames) {
    Json cam = nullptr;
    if (f.camera_W) {
      cam = {FixedValue(f.camera_W->x(), kMetres), FixedValue(f.camera_W->y(), kMetres),
             FixedValue(f.camera_W->z(), kMetres)};
    }
    j["frames"].push_back({{"frame", f.frame},
                           {"iteration", f.iteration},
                           {"camera", cam},
                           {"observations", f.observations},
                           {"as_own_class", f.own_class}});
  }
  return j.dump(2) + "\n";
}

}  // namespace

std::string RunObject(const ObjectOptions& options, app::StageContext& ctx) {
  const RunHistory h = RunHistory::Open(*ctx.db, ctx.run_dir);
  const std::unique_ptr<world::World> world =
      LoadRunWorld(options.world, ctx.run_dir, h.labels().name());
  if (!world) {
    throw Error(io::RunLayout(ctx.run_dir).world().string(), "",
                "not found: object needs the run's ground truth (give --world)");
  }
  const ObjectSelection selection = Select(options, h, *world);
  const metrics::GroundTruth truth = metrics::BuildGroundTruth(*world, h.grid().resolution());
  const ObjectReport report = BuildObjectReport(h, *world, truth, selection, options.thresholds,
                                                static_cast<size_t>(options.top_frames));
  Require(report.surface_voxels > 0, world->file.string(), "objects",
          Subject(h, *world, selection) + " has no surface voxel inside the world's bounds");
  ctx.run->AddArtifact(db::Role::kIn, world->file);
  return options.output == Format::kJson ? JsonText(h, *world, report, options.thresholds)
                                         : TableText(h, *world, report, options.thresholds);
}

}  // namespace semexp::stages
