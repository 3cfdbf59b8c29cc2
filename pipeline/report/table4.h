#pragma once

// The paper's Table 4 over many runs: per configuration, final coverage, detected and
// sufficiently labelled objects (mean ± 95 % interval over seeds).

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/report/run_data.h"
#include "pipeline/report/stats.h"

namespace semexp::report {

// The paper's (or any reference's) row for a configuration.
struct ReferenceRow {
  std::string configuration;
  double coverage_percent = 0;
  int detected = 0;
  int sufficiently_labelled = 0;
};

struct Table4Row {
  std::string configuration;
  std::string label;  // RunData::Label()
  std::string slug;   // RunData::Slug(): the CSV's utility column
  int seeds = 0;
  int objects = 0;           // ground-truth objects (of the first run)
  Summary coverage_percent;  // final iteration's PaperCoverage, %
  std::string coverage_of;   // what that is over (RunData::CoverageName of the first run)
  Summary coverage_bounds_percent;  // final iteration's coverage of the bounds box, %
  Summary detected;          // objects detected at the final iteration
  Summary sufficiently_labelled;
  // Of the final map's labelled surface voxels (n = 0 when a run has no ground truth).
  Summary label_accuracy_percent;  // their class is the ground truth's, %
  Summary ece;                     // expected calibration error of their fused confidences
  std::string fusion;              // the first run's fuse --fusion
  std::optional<ReferenceRow> reference;
};

std::vector<Table4Row> BuildTable4(const std::vector<Group>& groups,
                                   const std::vector<ReferenceRow>& reference);

// Reads a reference CSV `configuration,coverage_percent,detected_objects,sufficiently_labelled`;
// throws Error naming the line and column.
std::vector<ReferenceRow> ReadReference(const std::filesystem::path& csv);

std::string Table4Markdown(const std::vector<Table4Row>& rows);
std::string Table4Latex(const std::vector<Table4Row>& rows);
// Columns: utility, coverage_percent, detected_objects, sufficiently_labelled, then
// coverage_ci95, detected_ci95, sufficiently_labelled_ci95 (95 % half-widths; empty for one
// seed), seeds, objects, coverage_of (what coverage_percent is over), coverage_bounds_percent,
// fusion, label_accuracy_percent, label_accuracy_ci95, ece, ece_ci95 (empty without ground truth).
std::string Table4Csv(const std::vector<Table4Row>& rows);

// The coverage column's heading: "coverage of NAME (%)" when every row's coverage is over the
// same box, else "coverage (%)".
std::string CoverageHeading(const std::vector<Table4Row>& rows);

// A CSV field as RFC 4180 has it: quoted (quotes doubled) when it holds a comma, quote or newline.
std::string CsvField(const std::string& text);

// `v` with `decimals` digits after the point ("%.*f").
std::string FormatFixed(double v, int decimals);

// "95.6" for one seed, "95.6 ± 1.2" for several (`decimals` digits).
std::string FormatSummary(const Summary& s, int decimals, const std::string& plus_minus = "±");

}  // namespace semexp::report
