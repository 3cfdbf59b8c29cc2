#pragma once

// Output helpers of semexp-audit: aligned terminal tables, CSV lines and number texts that are
// exact where a test compares them and short where a person reads them.

#include <string>
#include <vector>

namespace semexp::audit {

// The output formats of every audit command.
enum class Format { kTable, kCsv, kJson };

// "table" | "csv" | "json"; throws UsageError naming `option` otherwise.
Format ParseFormat(const std::string& text, const std::string& option);

// A table for a terminal: a header row and data rows, every column as wide as its widest cell,
// two spaces apart; numeric columns right-aligned, text left-aligned; no trailing blanks.
class Table {
 public:
  enum class Align { kLeft, kRight };
  struct Column {
    std::string header;
    Align align = Align::kLeft;
  };

  explicit Table(std::vector<Column> columns);
  // A row of exactly one cell per column.
  void AddRow(std::vector<std::string> cells);
  bool empty() const { return rows_.empty(); }
  std::string Text() const;

 private:
  std::vector<Column> columns_;
  std::vector<std::vector<std::string>> rows_;
};

// One CSV line (RFC 4180 quoting where needed) with its newline.
std::string CsvLine(const std::vector<std::string>& fields);

// The shortest text that reads back as the same float: confidences and occupancies are floats
// stored as doubles (0.8F is stored as 0.800000011920929 and printed "0.8").
std::string FloatText(double stored);
// `value` rounded to the float `FloatText` prints (for JSON, which prints doubles).
double FloatValue(double stored);
// Fixed-point text with `decimals` digits ("-0.000" printed as "0.000").
std::string FixedText(double value, int decimals);
// `value` rounded to `decimals` decimal digits (for JSON).
double FixedValue(double value, int decimals);

// Up to `n` of `names` closest to `wrong` (edit distance, ties in the given order), joined by
// ", ": the "did you mean" of an unknown class or object name.
std::string ClosestNames(const std::vector<std::string>& names, const std::string& wrong,
                         size_t n = 5);

}  // namespace semexp::audit
