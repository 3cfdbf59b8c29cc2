#include "pipeline/report/table4.h"

#include <array>
#include <cstdio>
#include <sstream>

#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"

namespace semexp::report {
namespace {

// Counts are integers for one seed, means with a decimal for several.
std::string Count(const Summary& s, const std::string& pm = "±") {
  return FormatSummary(s, s.n > 1 ? 1 : 0, pm);
}

std::string Latex(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '_' || c == '%' || c == '&' || c == '#') out += '\\';
    out += c;
  }
  return out;
}

std::string LatexSummary(const Summary& s, int decimals) {
  if (s.n <= 1) return FormatFixed(s.mean, decimals);
  // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string&&.
  std::string out = "$";
  out += FormatFixed(s.mean, decimals);
  out += " \\pm ";
  out += FormatFixed(s.half_width, decimals);
  return out + "$";
}

std::string Name(const Table4Row& r) { return r.label; }

}  // namespace

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

std::string FormatFixed(double v, int decimals) {
  std::array<char, 64> buf{};
  std::snprintf(buf.data(), buf.size(), "%.*f", decimals, v);
  return buf.data();
}

std::string FormatSummary(const Summary& s, int decimals, const std::string& plus_minus) {
  if (s.n <= 1) return FormatFixed(s.mean, decimals);
  return FormatFixed(s.mean, decimals) + " " + plus_minus + " " +
         FormatFixed(s.half_width, decimals);
}

std::vector<Table4Row> BuildTable4(const std::vector<Group>& groups,
                                   const std::vector<ReferenceRow>& reference) {
  std::vector<Table4Row> rows;
  for (const Group& g : groups) {
    Table4Row row;
    row.configuration = g.configuration;
    row.label = g.label;
    row.slug = g.runs.front()->Slug();
    row.seeds = static_cast<int>(g.runs.size());
    row.objects = static_cast<int>(g.runs.front()->objects.size());
    row.coverage_of = g.runs.front()->CoverageName();
    row.fusion = g.runs.front()->fusion;
    std::vector<double> coverage, coverage_bounds, detected, sufficient, accuracy, ece;
    bool calibrated = true;
    for (const RunData* run : g.runs) {
      const IterationRow& last = run->iterations.back();
      coverage.push_back(100.0 * PaperCoverage(last));
      coverage_bounds.push_back(100.0 * last.coverage_bounds);
      detected.push_back(run->detected());
      sufficient.push_back(run->sufficiently_labelled());
      calibrated = calibrated && last.label_accuracy && last.ece;
      if (calibrated) {
        accuracy.push_back(100.0 * *last.label_accuracy);
        ece.push_back(*last.ece);
      }
    }
    if (calibrated) {
      row.label_accuracy_percent = Summarize(accuracy);
      row.ece = Summarize(ece);
    }
    row.coverage_percent = Summarize(coverage);
    row.coverage_bounds_percent = Summarize(coverage_bounds);
    row.detected = Summarize(detected);
    row.sufficiently_labelled = Summarize(sufficient);
    for (const ReferenceRow& ref : reference) {
      if (ref.configuration == g.configuration && g.runs.front()->PaperSetup()) {
        row.reference = ref;
      }
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

std::vector<ReferenceRow> ReadReference(const fs::path& csv) {
  std::istringstream in(ReadFile(csv));
  std::string line;
  std::vector<ReferenceRow> rows;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (number == 1 || line.empty() || line[0] == '#') continue;  // header, comments
    std::vector<std::string> cells;
    std::istringstream cols(line);
    std::string cell;
    while (std::getline(cols, cell, ',')) cells.push_back(cell);
    const std::string where = "line " + std::to_string(number);
    Require(cells.size() == 4, csv.string(), where, "expected 4 columns");
    ReferenceRow r;
    r.configuration = cells[0];
    try {
      r.coverage_percent = std::stod(cells[1]);
      r.detected = std::stoi(cells[2]);
      r.sufficiently_labelled = std::stoi(cells[3]);
    } catch (const std::exception&) {
      throw Error(csv.string(), where, "expected numbers in columns 2-4");
    }
    rows.push_back(r);
  }
  return rows;
}

std::string CoverageHeading(const std::vector<Table4Row>& rows) {
  for (const Table4Row& r : rows) {
    if (r.coverage_of != rows.front().coverage_of) return "coverage (%)";
  }
  if (rows.empty()) return "coverage (%)";
  std::string heading = "coverage of ";
  heading.append(rows.front().coverage_of).append(" (%)");
  return heading;
}

std::string Table4Markdown(const std::vector<Table4Row>& rows) {
  bool any_reference = false;
  bool any_box = false;
  for (const Table4Row& r : rows) {
    any_reference = any_reference || r.reference.has_value();
    any_box = any_box || r.coverage_of != "the bounds box";
  }
  std::string md = "| configuration | seeds | " + CoverageHeading(rows) +
                   " | detected objects | sufficiently labelled |";
  std::string rule = "|---|---:|---:|---:|---:|";
  if (any_box) {
    md += " coverage of the bounds box (%) |";
    rule += "---:|";
  }
  if (any_reference) {
    md += " paper: coverage (%) | paper: detected | paper: sufficiently labelled |";
    rule += "---:|---:|---:|";
  }
  md += "\n" + rule + "\n";
  for (const Table4Row& r : rows) {
    md += "| " + Name(r) + " | " + std::to_string(r.seeds) + " | " +
          FormatSummary(r.coverage_percent, 1) + " | " + Count(r.detected) + " / " +
          std::to_string(r.objects) + " | " + Count(r.sufficiently_labelled) + " |";
    if (any_box) md.append(" ").append(FormatSummary(r.coverage_bounds_percent, 1)).append(" |");
    if (any_reference) {
      if (r.reference) {
        md += ' ';
        md += FormatFixed(r.reference->coverage_percent, 1) + " | " +
              std::to_string(r.reference->detected) + " | " +
              std::to_string(r.reference->sufficiently_labelled) + " |";
      } else {
        md += " | | |";
      }
    }
    md += "\n";
  }
  return md;
}

std::string Table4Latex(const std::vector<Table4Row>& rows) {
  std::string tex =
      "% Table 4 (generated by semexp-report). Needs \\usepackage{booktabs}.\n"
      "\\begin{tabular}{lrrrr}\n\\toprule\n"
      "Utility & Seeds & Coverage (\\%) & Detected objects & Sufficiently labelled \\\\\n"
      "\\midrule\n";
  for (const Table4Row& r : rows) {
    tex += Latex(Name(r)) + " & " + std::to_string(r.seeds) + " & " +
           LatexSummary(r.coverage_percent, 1) + " & " +
           LatexSummary(r.detected, r.detected.n > 1 ? 1 : 0) + " & " +
           LatexSummary(r.sufficiently_labelled, r.sufficiently_labelled.n > 1 ? 1 : 0) + " \\\\\n";
  }
  tex += "\\bottomrule\n\\end{tabular}\n";
  return tex;
}

std::string Table4Csv(const std::vector<Table4Row>& rows) {
  std::string csv =
      "utility,coverage_percent,detected_objects,sufficiently_labelled,coverage_ci95,"
      "detected_ci95,sufficiently_labelled_ci95,seeds,objects,coverage_of,coverage_bounds_percent,"
      "fusion,label_accuracy_percent,label_accuracy_ci95,ece,ece_ci95\n";
  auto ci = [](const Summary& s) { return s.n > 1 ? FormatFixed(s.half_width, 4) : std::string(); };
  auto mean = [](const Summary& s) { return s.n > 0 ? FormatFixed(s.mean, 4) : std::string(); };
  for (const Table4Row& r : rows) {
    const std::string& name = r.slug;
    csv += name + "," + FormatFixed(r.coverage_percent.mean, 4) + "," +
           FormatFixed(r.detected.mean, 4) + "," + FormatFixed(r.sufficiently_labelled.mean, 4) +
           "," + ci(r.coverage_percent) + "," + ci(r.detected) + "," + ci(r.sufficiently_labelled) +
           "," + std::to_string(r.seeds) + "," + std::to_string(r.objects) + "," +
           CsvField(r.coverage_of) + "," + FormatFixed(r.coverage_bounds_percent.mean, 4) + "," +
           CsvField(r.fusion) + "," + mean(r.label_accuracy_percent) + "," +
           ci(r.label_accuracy_percent) + "," + mean(r.ece) + "," + ci(r.ece) + "\n";
  }
  return csv;
}

}  // namespace semexp::report
