#include "pipeline/core/labels.h"

#include <array>
#include <cstdio>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "pipeline/core/error.h"
#include "pipeline/core/paths.h"

namespace semexp {
namespace {

int ParseInt(const std::string& text, const std::string& file, const std::string& field, int lo,
             int hi) {
  size_t used = 0;
  int value = 0;
  try {
    value = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  Require(used == text.size() && !text.empty() && value >= lo && value <= hi, file, field,
          "expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got '" +
              text + "'");
  return value;
}

}  // namespace

LabelSet LabelSet::Load(const std::string& path) {
  std::ifstream in(path);
  Require(in.good(), path, "", "cannot open label set");
  LabelSet set;
  set.name_ = std::filesystem::path(path).stem().string();
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line_no == 1) {
      Require(line == "id,name,r,g,b", path, "line 1", "expected the header 'id,name,r,g,b'");
      continue;
    }
    if (line.empty()) continue;
    std::vector<std::string> cols;
    std::stringstream ss(line);
    std::string col;
    while (std::getline(ss, col, ',')) cols.push_back(col);
    const std::string where = "line " + std::to_string(line_no);
    Require(cols.size() == 5, path, where, "expected 5 columns id,name,r,g,b");
    LabelClass c;
    c.id = ParseInt(cols[0], path, where + " id", 0, 254);
    Require(c.id == static_cast<int>(set.classes_.size()), path, where + " id",
            "ids must be 0, 1, 2, ... in order");
    c.name = cols[1];
    Require(!c.name.empty() && !set.by_name_.contains(c.name), path, where + " name",
            "expected a unique, non-empty name");
    for (int k = 0; k < 3; ++k) {
      c.color[static_cast<size_t>(k)] = static_cast<uint8_t>(
          ParseInt(cols[static_cast<size_t>(k) + 2], path, where + " rgb", 0, 255));
    }
    set.by_name_[c.name] = c.id;
    set.classes_.push_back(c);
  }
  Require(!set.classes_.empty(), path, "", "label set has no classes");
  return set;
}

LabelSet LabelSet::LoadNamed(const std::string& name) {
  Require(
      !name.empty() && name.find('/') == std::string::npos && name.find("..") == std::string::npos,
      "", "label_set", "expected a label set name such as 'ade20k150', got '" + name + "'");
  const auto path = DataDir() / "labels" / (name + ".csv");
  Require(std::filesystem::exists(path), path.string(), "label_set",
          "unknown label set '" + name + "'");
  return Load(path.string());
}

std::optional<int> LabelSet::Find(const std::string& name) const {
  auto it = by_name_.find(name);
  if (it == by_name_.end()) return std::nullopt;
  return it->second;
}

std::string RgbHex(const Rgb& c) {
  std::array<char, 8> s{};
  std::snprintf(s.data(), s.size(), "#%02x%02x%02x", c[0], c[1], c[2]);
  return s.data();
}

}  // namespace semexp
