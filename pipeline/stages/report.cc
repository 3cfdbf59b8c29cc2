#include "pipeline/stages/report.h"

#include <algorithm>
#include <map>
#include <set>

#include "pipeline/app/cli.h"
#include "pipeline/app/recorded_options.h"
#include "pipeline/app/stage.h"
#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"
#include "pipeline/core/paths.h"
#include "pipeline/core/progress.h"
#include "pipeline/io/run_layout.h"
#include "pipeline/report/figures.h"
#include "pipeline/report/html.h"
#include "pipeline/report/table4.h"
#include "pipeline/stages/explore_options.h"
#include "pipeline/stages/map_record.h"
#include "pipeline/stages/map_choices.h"

namespace semexp::stages {

using namespace semexp::report;

namespace {

// The configuration a run's explore and fuse recorded, through their own option sets.
RunConfiguration RecordedConfiguration(db::Database& db, const fs::path& run_dir) {
  RunConfiguration c;
  if (app::RecordedOptionsJson(db, "explore")) {
    const ExploreOptions explore = RecordedExploreOptions(db, run_dir);
    c.utility = explore.utility;
    c.name = explore.name;
    c.interest = explore.interest;
    c.seed = static_cast<int64_t>(explore.seed);
    c.compat = app::ChoiceName(kCompatNames, explore.compat);
  }
  if (const std::optional<MapRecord> fused = RecordedMap(db, run_dir)) {
    c.fusion = app::ChoiceName(kFusionNames, fused->integrator.fusion);
  }
  return c;
}

const Group* Find(const std::vector<Group>& groups, const std::string& name) {
  for (const Group& g : groups) {
    if (g.configuration == name && g.runs.front()->PaperSetup()) return &g;
  }
  return nullptr;
}

std::string Pct(double v) { return FormatFixed(v, 1) + " %"; }

double MeanFinal(const Group& g, double (*f)(const RunData&)) {
  double sum = 0;
  for (const RunData* r : g.runs) sum += f(*r);
  return sum / static_cast<double>(g.runs.size());
}
double FinalCoverage(const RunData& r) {
  return CoveragePercent(r, r.iterations.size() - 1, nullptr);
}
double Detected(const RunData& r) { return r.detected(); }
double Sufficient(const RunData& r) { return r.sufficiently_labelled(); }

// First iteration at which the group's mean coverage reaches `percent`, or -1.
int FirstReaching(const Group& g, double percent) {
  const MeanSeries m = MeanOverRuns(g, CoveragePercent, nullptr);
  for (size_t i = 0; i < m.x.size(); ++i) {
    if (m.mean[i] >= percent) return static_cast<int>(m.x[i]);
  }
  return -1;
}

// The paper's claims (§4.2) that these runs can confirm or contradict.
std::vector<Finding> CheckClaims(const std::vector<Group>& groups) {
  std::vector<Finding> out;
  for (const char* name : {"volumetric", "svoi"}) {
    if (const Group* g = Find(groups, name)) {
      const double c = MeanFinal(*g, FinalCoverage);
      out.push_back({std::string(name) + " covers at least 85 % of the house",
                     name + std::string(": ") + Pct(c), c >= 85.0});
    }
  }
  for (const char* name : {"volumetric", "svv", "svoi"}) {
    if (const Group* g = Find(groups, name)) {
      const double d = MeanFinal(*g, Detected);
      const size_t n = g->runs.front()->objects.size();
      if (n == 0) continue;
      // Name what was missed: usually a small object seen only from afar (few voxels).
      std::set<std::string> missed;
      for (const RunData* r : g->runs) {
        for (const ObjectRow& o : r->objects) {
          if (!o.detected) {
            missed.insert(o.name + " (" + std::to_string(o.occupied_with_class) + " of " +
                          std::to_string(o.surface_voxels) + " surface voxels with its class)");
          }
        }
      }
      std::string ours = std::string(name) + ": " + FormatFixed(d, 1) + " of " + std::to_string(n);
      if (!missed.empty()) {
        ours += "; not detected:";
        for (const std::string& m : missed) ours += " " + m;
      }
      out.push_back(
          {std::string(name) + " detects all objects", ours, d >= static_cast<double>(n)});
    }
  }
  if (const Group* vol = Find(groups, "volumetric")) {
    const double v = MeanFinal(*vol, FinalCoverage);
    for (const char* name : {"pure_entropy", "average_entropy", "occlusion_aware"}) {
      if (const Group* g = Find(groups, name)) {
        const double c = MeanFinal(*g, FinalCoverage);
        out.push_back({std::string(name) + " covers less than volumetric",
                       std::string(name) + " " + Pct(c) + ", volumetric " + Pct(v), c < v});
      }
    }
  }
  const Group* svoi = Find(groups, "svoi");
  const Group* person = Find(groups, "svoi_person");
  if (svoi != nullptr && person != nullptr && !svoi->runs.front()->objects.empty()) {
    const double a = MeanFinal(*svoi, Sufficient);
    const double b = MeanFinal(*person, Sufficient);
    out.push_back({"svoi_person sufficiently labels more objects than svoi (paper: 9 vs 8)",
                   "svoi_person " + FormatFixed(b, 1) + ", svoi " + FormatFixed(a, 1), b > a});
  }
  if (const Group* vol = Find(groups, "volumetric"); vol != nullptr && svoi != nullptr) {
    const int a = FirstReaching(*svoi, 85.0);
    const int b = FirstReaching(*vol, 85.0);
    auto text = [](int it) {
      return it < 0 ? std::string("never") : "iteration " + std::to_string(it);
    };
    out.push_back({"svoi reaches 85 % coverage no later than volumetric",
                   "svoi at " + text(a) + ", volumetric at " + text(b),
                   a >= 0 && (b < 0 || a <= b)});
  }
  return out;
}

void CheckWorlds(const std::vector<RunData>& runs, bool force) {
  for (const RunData& r : runs) {
    if (r.world_sha256 == runs.front().world_sha256) continue;
    if (force) return;
    throw Error(io::RunLayout(r.dir).world().string(), "sha256",
                "run is of a different world (" + (r.world_name.empty() ? "none" : r.world_name) +
                    ") than " + runs.front().dir.string() + " (" +
                    (runs.front().world_name.empty() ? "none" : runs.front().world_name) +
                    "); compare runs of one world, or pass --force");
  }
}

std::string MapFileName(const RunData& r) {
  return r.Slug() + "_seed" + std::to_string(r.seed) + ".png";
}

}  // namespace

void ReportOptions::Check() const {
  if (runs.empty()) throw UsageError("RUN", "expected at least one run directory");
  if (title.find('\n') != std::string::npos) throw UsageError("--title", "expected one line");
}

void RunReport(const ReportOptions& options, app::StageContext& ctx) {
  // Everything is read and checked before anything is written.
  std::vector<RunData> runs;
  Progress progress("report (reading runs)", options.runs.size(), ctx.progress);
  for (const std::string& dir : options.runs) {
    runs.push_back(LoadRunData(dir, RecordedConfiguration));
    progress.Tick();
  }
  progress.Done();
  CheckWorlds(runs, options.force);
  for (size_t i = 0; i < runs.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      Require(fs::weakly_canonical(runs[i].dir) != fs::weakly_canonical(runs[j].dir),
              runs[i].dir.string(), "", "run given twice");
      Require(!(runs[i].configuration == runs[j].configuration &&
                runs[i].Label() == runs[j].Label() && runs[i].seed == runs[j].seed),
              runs[i].dir.string(), "seed",
              "same configuration '" + runs[i].Label() + "' and seed " +
                  std::to_string(runs[i].seed) + " as " + runs[j].dir.string());
    }
  }
  std::vector<ReferenceRow> reference;
  std::string reference_note;
  // The paper's numbers and claims are about its house; other worlds get neither.
  const bool paper_world = runs.front().world_name == "paper_house";
  if (options.reference == "paper" && !paper_world) {
    ctx.Log("runs are not of paper_house: the paper's Table 4 and claims are left out");
  } else if (options.reference != "none") {
    const fs::path csv = options.reference == "paper" ? DataDir() / "paper" / "table4.csv"
                                                      : fs::path(options.reference);
    reference = ReadReference(csv);
    reference_note = options.reference == "paper"
                         ? "Ashour et al. 2020, Table 4 (one run per utility)"
                         : csv.string();
  }
  const std::vector<Group> groups = GroupRuns(runs);

  IndexPage page;
  page.title =
      options.title.empty() ? "semexp report: " + ctx.run_dir.filename().string() : options.title;
  page.version = app::Version();
  page.reference = reference_note;
  page.table = BuildTable4(groups, reference);
  if (paper_world) page.findings = CheckClaims(groups);
  for (const Group& g : groups) page.runs.insert(page.runs.end(), g.runs.begin(), g.runs.end());

  StagingDir figures(ctx.run_dir / "figures");
  page.figures = WriteComparisonFigures(figures.path(), groups, options.classes);
  fs::create_directories(figures.path() / "maps");
  for (const RunData* r : page.runs) {
    const auto map = std::find_if(r->map_figures.begin(), r->map_figures.end(),
                                  [](const fs::path& p) { return p.filename() == "map.png"; });
    if (map == r->map_figures.end()) {
      ctx.Log(r->dir.string() + ": no figures/map.png (run semexp-render): left out of Fig. 12");
      continue;
    }
    fs::copy_file(*map, figures.path() / "maps" / MapFileName(*r));
    page.maps.push_back(
        {r->Label() + ", seed " + std::to_string(r->seed), "figures/maps/" + MapFileName(*r)});
  }

  for (const RunData& r : runs) {
    const io::RunLayout run(r.dir);
    for (const fs::path& f : {run.db(), run.metrics().iterations_csv()}) {
      if (fs::exists(f)) ctx.run->AddArtifact(db::Role::kIn, f);
    }
  }
  figures.Commit();
  WriteFileAtomic(ctx.run_dir / "table4.md", Table4Markdown(page.table));
  WriteFileAtomic(ctx.run_dir / "table4.tex", Table4Latex(page.table));
  WriteFileAtomic(ctx.run_dir / "table4.csv", Table4Csv(page.table));
  WriteFileAtomic(ctx.run_dir / "label_stability.csv", LabelStabilityCsv(page.runs));
  WriteFileAtomic(ctx.run_dir / "index.html", RenderIndex(page));
  for (const auto& entry : fs::recursive_directory_iterator(figures.target())) {
    if (entry.is_regular_file()) ctx.run->AddArtifact(db::Role::kOut, entry.path());
  }
  for (const char* f :
       {"table4.md", "table4.tex", "table4.csv", "label_stability.csv", "index.html"}) {
    ctx.run->AddArtifact(db::Role::kOut, ctx.run_dir / f);
  }
  ctx.Log("report of " + std::to_string(runs.size()) + " runs (" + std::to_string(groups.size()) +
          " configurations) in " + (ctx.run_dir / "index.html").string());
}

}  // namespace semexp::stages
