#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

namespace semexp {

using Rgb = std::array<uint8_t, 3>;

// "#rrggbb" (lower-case hex), as HTML, gnuplot and three.js take colours.
std::string RgbHex(const Rgb& c);

// One class of a label set: id is the model output index (ADE20K: 0..149); label images store
// id + 1 so that 0 means "none".
struct LabelClass {
  int id = 0;
  std::string name;
  Rgb color{};
};

// A label set read from a CSV with the header `id,name,r,g,b` (data/labels/<name>.csv).
class LabelSet {
 public:
  // Reads and validates `path`; throws Error naming the line and column.
  static LabelSet Load(const std::string& path);
  // Loads data/labels/<name>.csv from the data directory (see DataDir()).
  static LabelSet LoadNamed(const std::string& name);

  const std::string& name() const { return name_; }
  size_t size() const { return classes_.size(); }
  const std::vector<LabelClass>& classes() const { return classes_; }
  bool Contains(int id) const { return id >= 0 && id < static_cast<int>(classes_.size()); }
  const LabelClass& at(int id) const { return classes_.at(static_cast<size_t>(id)); }
  // Class id by exact name, or nullopt.
  std::optional<int> Find(const std::string& name) const;

 private:
  std::string name_;
  std::vector<LabelClass> classes_;
  std::unordered_map<std::string, int> by_name_;
};

}  // namespace semexp
