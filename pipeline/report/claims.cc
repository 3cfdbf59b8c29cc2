#include "pipeline/report/claims.h"

#include <cmath>
#include <functional>
#include <map>

#include "pipeline/report/figures.h"
#include "pipeline/report/table4.h"

namespace semexp::report {
namespace {

using Value = std::function<double(const RunData&)>;

const Group* Find(const std::vector<Group>& groups, const std::string& name) {
  for (const Group& g : groups) {
    if (g.configuration == name && g.runs.front()->PaperSetup()) return &g;
  }
  return nullptr;
}

double FinalCoverage(const RunData& r) { return CoveragePercent(r, r.iterations.size() - 1, nullptr); }
double Detected(const RunData& r) { return r.detected(); }
double Sufficient(const RunData& r) { return r.sufficiently_labelled(); }

// First iteration at which the run's coverage reaches `percent`; one past its last when never.
double FirstReaching(const RunData& r, double percent) {
  for (size_t i = 0; i < r.iterations.size(); ++i) {
    if (CoveragePercent(r, i, nullptr) >= percent) return r.iterations[i].iteration;
  }
  return r.iterations.empty() ? 0 : r.iterations.back().iteration + 1;
}

// "87.3 %" or "87.3 ± 1.2 %" over the group's runs (no interval when every run gives the same).
std::string MeanText(const Group& g, const Value& value, const std::string& unit, int decimals) {
  std::vector<double> v;
  for (const RunData* r : g.runs) v.push_back(value(*r));
  const Summary s = Summarize(v);
  std::string text = decimals == 0 ? FormatCount(s.mean) : FormatFixed(s.mean, decimals);
  if (s.n > 1 && s.half_width > 0) text += " ± " + FormatFixed(s.half_width, decimals == 0 ? 1 : decimals);
  return text + unit;
}

// Seeds and differences value(a) - value(b) of the seeds both groups ran (b = nullptr: value(a)
// minus `offset`).
void Pair(const Group& a, const Group* b, const Value& value, double offset, Finding& f) {
  std::map<int64_t, const RunData*> b_runs;
  if (b != nullptr) {
    for (const RunData* r : b->runs) b_runs[r->seed] = r;
  }
  for (const RunData* r : a.runs) {
    double other = offset;
    if (b != nullptr) {
      const auto it = b_runs.find(r->seed);
      if (it == b_runs.end()) continue;
      other = value(*it->second);
    }
    f.seeds.push_back(r->seed);
    f.per_seed.push_back(value(*r) - other);
  }
  f.difference = Summarize(f.per_seed);
}

// Seeds on which the claim holds: a positive difference, or 0 for an "every" claim.
int Holds(const Finding& f) {
  int n = 0;
  for (double d : f.per_seed) n += (f.kind == ClaimKind::kEvery ? d == 0 : d > 0) ? 1 : 0;
  return n;
}

std::string SeedsText(const Group& g) {
  return g.runs.size() == 1 ? "" : " (" + std::to_string(g.runs.size()) + " seeds)";
}

// What a group missed: per object, in how many seeds (one seed: its voxel counts).
std::string Missed(const Group& g) {
  std::map<std::string, int> seeds;
  std::map<std::string, std::string> detail;
  for (const RunData* r : g.runs) {
    for (const ObjectRow& o : r->objects) {
      if (o.detected) continue;
      ++seeds[o.name];
      detail[o.name] = std::to_string(o.occupied_with_class) + " of " +
                       std::to_string(o.surface_voxels) + " surface voxels with its class";
    }
  }
  std::string text;
  for (const auto& [name, n] : seeds) {
    text += text.empty() ? "; not detected: " : ", ";
    text += name + " (" +
            (g.runs.size() == 1 ? detail[name]
                                : "in " + std::to_string(n) + " of " +
                                      std::to_string(g.runs.size()) + " seeds") +
            ")";
  }
  return text;
}

void CoverageClaims(const std::vector<Group>& groups, std::vector<Finding>& out) {
  for (const char* name : {"volumetric", "svoi"}) {
    const Group* g = Find(groups, name);
    if (g == nullptr) continue;
    Finding f;
    f.claim = std::string(name) + " covers at least 85 % of the house";
    f.ours = std::string(name) + ": " + MeanText(*g, FinalCoverage, " %", 1) + SeedsText(*g);
    f.unit = "points";
    Pair(*g, nullptr, FinalCoverage, 85.0, f);
    out.push_back(f);
  }
  const Group* vol = Find(groups, "volumetric");
  if (vol == nullptr) return;
  for (const char* name : {"pure_entropy", "average_entropy", "occlusion_aware"}) {
    const Group* g = Find(groups, name);
    if (g == nullptr) continue;
    Finding f;
    f.claim = std::string(name) + " covers less than volumetric";
    f.ours = std::string(name) + " " + MeanText(*g, FinalCoverage, " %", 1) + ", volumetric " +
             MeanText(*vol, FinalCoverage, " %", 1);
    f.unit = "points";
    Pair(*vol, g, FinalCoverage, 0, f);
    out.push_back(f);
  }
}

void ObjectClaims(const std::vector<Group>& groups, std::vector<Finding>& out) {
  for (const char* name : {"volumetric", "svv", "svoi"}) {
    const Group* g = Find(groups, name);
    if (g == nullptr || g->runs.front()->objects.empty()) continue;
    const double all = static_cast<double>(g->runs.front()->objects.size());
    Finding f;
    f.claim = std::string(name) + " detects all objects";
    f.ours = std::string(name) + ": " + MeanText(*g, Detected, "", 0) + " of " + FormatCount(all) +
             SeedsText(*g) + Missed(*g);
    f.unit = "objects";
    f.kind = ClaimKind::kEvery;
    Pair(*g, nullptr, Detected, all, f);
    out.push_back(f);
  }
  const Group* svoi = Find(groups, "svoi");
  const Group* person = Find(groups, "svoi_person");
  if (svoi != nullptr && person != nullptr && !svoi->runs.front()->objects.empty()) {
    Finding f;
    f.claim = "svoi_person sufficiently labels more objects than svoi (paper: 9 vs 8)";
    f.ours = "svoi_person " + MeanText(*person, Sufficient, "", 0) + ", svoi " +
             MeanText(*svoi, Sufficient, "", 0);
    f.unit = "objects";
    Pair(*person, svoi, Sufficient, 0, f);
    out.push_back(f);
  }
}

void SpeedClaim(const std::vector<Group>& groups, std::vector<Finding>& out) {
  const Group* vol = Find(groups, "volumetric");
  const Group* svoi = Find(groups, "svoi");
  if (vol == nullptr || svoi == nullptr) return;
  const Value reach = [](const RunData& r) { return FirstReaching(r, 85.0); };
  Finding f;
  f.claim = "svoi reaches 85 % coverage no later than volumetric";
  f.ours = "first iteration at 85 % (one past the last when never): svoi " +
           MeanText(*svoi, reach, "", 0) + ", volumetric " + MeanText(*vol, reach, "", 0);
  f.unit = "iterations";
  Pair(*vol, svoi, reach, 0, f);
  out.push_back(f);
}

}  // namespace

const char* VerdictName(Verdict verdict) {
  switch (verdict) {
    case Verdict::kAgrees:
      return "agrees";
    case Verdict::kDisagrees:
      return "disagrees";
    case Verdict::kCannotTell:
      break;
  }
  return "cannot tell";
}

std::string FormatCount(double v) {
  return std::abs(v - std::round(v)) < 1e-9 ? std::to_string(static_cast<int64_t>(std::round(v)))
                                            : FormatFixed(v, 1);
}

void DecideClaims(std::vector<Finding>& findings) {
  std::vector<double> p;
  for (Finding& f : findings) {
    f.p = f.per_seed.size() >= 2 ? SignFlipPValue(f.per_seed) : 1.0;
    p.push_back(f.p);
  }
  const std::vector<double> holm = HolmAdjust(p);
  for (size_t i = 0; i < findings.size(); ++i) {
    Finding& f = findings[i];
    f.p_holm = holm[i];
    f.holds = Holds(f);
    const bool rejected = f.p_holm < kClaimLevel;
    f.verdict = Verdict::kCannotTell;
    if (rejected) f.verdict = f.difference.mean > 0 ? Verdict::kAgrees : Verdict::kDisagrees;
    if (f.kind == ClaimKind::kEvery && !rejected && f.per_seed.size() >= 2) {
      bool every = true;
      for (double d : f.per_seed) every = every && d == 0;
      if (every) f.verdict = Verdict::kAgrees;
    }
  }
}

std::vector<Finding> CheckClaims(const std::vector<Group>& groups) {
  std::vector<Finding> out;
  CoverageClaims(groups, out);
  ObjectClaims(groups, out);
  SpeedClaim(groups, out);
  DecideClaims(out);
  return out;
}

namespace {

std::string Number(double v, int decimals) {
  return std::isfinite(v) ? FormatFixed(v, decimals) : "";
}

}  // namespace

std::string HoldsText(const Finding& f) {
  return std::to_string(f.holds) + " of " + std::to_string(f.seeds.size()) +
         (f.seeds.size() == 1 ? " seed" : " seeds");
}

std::string FindingsCsv(const std::vector<Finding>& findings) {
  std::string csv = "claim,verdict,seeds,holds,difference,ci_low,ci_high,unit,p,p_holm,ours\n";
  for (const Finding& f : findings) {
    const Summary& d = f.difference;
    csv += CsvField(f.claim) + "," + VerdictName(f.verdict) + "," + std::to_string(f.seeds.size()) +
           "," + std::to_string(f.holds) + "," + Number(d.mean, 3) + "," + Number(d.mean - d.half_width, 3) + "," +
           Number(d.mean + d.half_width, 3) + "," + f.unit + "," + Number(f.p, 4) + "," +
           Number(f.p_holm, 4) + "," + CsvField(f.ours) + "\n";
  }
  return csv;
}

std::string FindingsMarkdown(const std::vector<Finding>& findings) {
  std::string md =
      "| claim | these runs | holds in | difference (95 % interval) | p | p (Holm) | verdict |\n"
      "|---|---|---|---|---:|---:|---|\n";
  for (const Finding& f : findings) {
    const Summary& d = f.difference;
    const std::string diff =
        FormatFixed(d.mean, 2) + " " + f.unit +
        (d.n > 1 ? " (" + FormatFixed(d.mean - d.half_width, 2) + " to " +
                       FormatFixed(d.mean + d.half_width, 2) + ")"
                 : "");
    md += "| " + f.claim + " | " + f.ours + " | " + HoldsText(f) + " | " + diff +
          " | " + FormatFixed(f.p, 3) + " | " + FormatFixed(f.p_holm, 3) + " | " +
          VerdictName(f.verdict) + " |\n";
  }
  return md;
}

}  // namespace semexp::report
