#include "pipeline/audit/text.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "pipeline/core/error.h"

namespace semexp::audit {

Format ParseFormat(const std::string& text, const std::string& option) {
  if (text == "table") return Format::kTable;
  if (text == "csv") return Format::kCsv;
  if (text == "json") return Format::kJson;
  throw UsageError(option, "expected table, csv or json, got '" + text + "'");
}

Table::Table(std::vector<Column> columns) : columns_(std::move(columns)) {}

void Table::AddRow(std::vector<std::string> cells) {
  if (cells.size() != columns_.size()) {
    throw std::logic_error("Table::AddRow: " + std::to_string(cells.size()) + " cells for " +
                           std::to_string(columns_.size()) + " columns");
  }
  rows_.push_back(std::move(cells));
}

std::string Table::Text() const {
  std::vector<size_t> width(columns_.size());
  for (size_t c = 0; c < columns_.size(); ++c) {
    width[c] = columns_[c].header.size();
    for (const auto& row : rows_) width[c] = std::max(width[c], row[c].size());
  }
  std::string text;
  auto line = [&](const std::vector<std::string>& cells) {
    std::string out;
    for (size_t c = 0; c < cells.size(); ++c) {
      const std::string pad(width[c] - cells[c].size(), ' ');
      const bool last = c + 1 == cells.size();
      if (c > 0) out += "  ";
      if (columns_[c].align == Align::kRight) {
        out += pad + cells[c];
      } else {
        out += cells[c];
        if (!last) out += pad;
      }
    }
    while (!out.empty() && out.back() == ' ') out.pop_back();
    text += out + "\n";
  };
  std::vector<std::string> headers;
  for (const Column& col : columns_) headers.push_back(col.header);
  line(headers);
  for (const auto& row : rows_) line(row);
  return text;
}

std::string CsvLine(const std::vector<std::string>& fields) {
  std::string line;
  for (size_t i = 0; i < fields.size(); ++i) {
    if (i > 0) line += ',';
    const std::string& f = fields[i];
    if (f.find_first_of(",\"\n\r") == std::string::npos) {
      line += f;
      continue;
    }
    line += '"';
    for (char c : f) line += c == '"' ? std::string("\"\"") : std::string(1, c);
    line += '"';
  }
  return line + "\n";
}

std::string FloatText(double stored) {
  std::array<char, 32> s{};
  const auto r = std::to_chars(s.data(), s.data() + s.size(), static_cast<float>(stored));
  return {s.data(), r.ptr};
}

double FloatValue(double stored) { return std::strtod(FloatText(stored).c_str(), nullptr); }

std::string FixedText(double value, int decimals) {
  std::array<char, 64> s{};
  std::snprintf(s.data(), s.size(), "%.*f", decimals, value);
  std::string text = s.data();
  // "-0.000": a rounded-away sign says nothing.
  if (text[0] == '-' && text.find_first_not_of("-0.") == std::string::npos) text.erase(0, 1);
  return text;
}

double FixedValue(double value, int decimals) {
  return std::strtod(FixedText(value, decimals).c_str(), nullptr);
}

namespace {

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string ClosestNames(const std::vector<std::string>& names, const std::string& wrong,
                         size_t n) {
  std::vector<std::pair<size_t, size_t>> ranked;  // (distance, index)
  for (size_t i = 0; i < names.size(); ++i) ranked.emplace_back(EditDistance(names[i], wrong), i);
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::string text;
  for (size_t k = 0; k < std::min(n, ranked.size()); ++k) {
    text += (k > 0 ? ", " : "") + names[ranked[k].second];
  }
  return text;
}

}  // namespace semexp::audit
