// PCD reading for annotated clouds (schemas/cloud.md): the file read in blocks, a strict header
// check, then fixed-offset copies per point (fuse reads ~300k points per frame) from the records
// of DATA binary or the decompressed columns of DATA binary_compressed. By hand rather than
// through pcl::PCDReader, which cannot tell a missing VIEWPOINT from the origin, reads it as float
// and reports problems on the console instead of naming the field.
#include <liblzf/lzf.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "pipeline/io/block_file.h"
#include "pipeline/io/pcd.h"
#include "pipeline/io/pcd_format.h"
#include "pipeline/core/error.h"

namespace semexp::io {

using cloud::AnnotatedCloud;
using cloud::AnnotatedPoint;
namespace {

// What the header says, before any check against our fields.
struct Header {
  std::vector<std::string> names;
  std::vector<std::string> types;
  std::vector<uint64_t> sizes;
  std::vector<uint64_t> counts;
  std::optional<uint64_t> width, height, points;
  std::optional<std::array<double, 7>> viewpoint;  // tx ty tz qw qx qy qz
  std::string data;                                // DATA's value
  size_t data_begin = 0;                           // first byte after the DATA line
};

// Larger point records are not PCDs anyone writes; the limit keeps a record within one block.
constexpr size_t kMaxRecord = size_t{1} << 16;
static_assert(kMaxRecord <= pcd::kBlock);

// The most bytes one byte of LZF data can decompress to.
constexpr uint64_t kLzfMaxRatio = 88;

// A field located in the point record.
struct Located {
  size_t offset = 0;
  bool present = false;
};

std::vector<std::string_view> Split(std::string_view line) {
  std::vector<std::string_view> tokens;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const size_t begin = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > begin) tokens.push_back(line.substr(begin, i - begin));
  }
  return tokens;
}

template <typename T>
std::optional<T> Parse(std::string_view text) {
  T value{};
  const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  if (result.ec != std::errc() || result.ptr != text.data() + text.size()) return std::nullopt;
  return value;
}

class HeaderReader {
 public:
  explicit HeaderReader(std::string file) : file_(std::move(file)) {}

  Header Read(std::string_view bytes) {
    Header h;
    size_t pos = 0;
    for (int line_no = 1; pos < bytes.size(); ++line_no) {
      const size_t eol = bytes.find('\n', pos);
      Require(eol != std::string_view::npos, file_, "header", "ends before its DATA line");
      std::string_view line = bytes.substr(pos, eol - pos);
      pos = eol + 1;
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      const auto tokens = Split(line);
      if (tokens.empty() || tokens[0][0] == '#') continue;
      const std::string key(tokens[0]);
      const std::vector<std::string_view> values(tokens.begin() + 1, tokens.end());
      where_ = "header line " + std::to_string(line_no) + " " + key;
      Require(seen_.insert(key).second, file_, where_, "appears twice");
      if (key == "VERSION") {
        Require(values.size() == 1 && (values[0] == "0.7" || values[0] == ".7"), file_, where_,
                "expected 0.7");
      } else if (key == "FIELDS") {
        for (auto v : values) h.names.emplace_back(v);
      } else if (key == "TYPE") {
        for (auto v : values) h.types.emplace_back(v);
      } else if (key == "SIZE") {
        h.sizes = Integers(values);
      } else if (key == "COUNT") {
        h.counts = Integers(values);
      } else if (key == "WIDTH") {
        h.width = Integer(values);
      } else if (key == "HEIGHT") {
        h.height = Integer(values);
      } else if (key == "POINTS") {
        h.points = Integer(values);
      } else if (key == "VIEWPOINT") {
        h.viewpoint = Viewpoint(values);
      } else if (key == "DATA") {
        Require(values.size() == 1, file_, where_, "expected one value");
        h.data = values[0];
        h.data_begin = pos;
        return h;
      } else {
        throw Error(file_, "header line " + std::to_string(line_no), "unknown key '" + key + "'");
      }
    }
    throw Error(file_, "header", bytes.empty() ? "empty file" : "ends before its DATA line");
  }

 private:
  std::vector<uint64_t> Integers(const std::vector<std::string_view>& values) const {
    std::vector<uint64_t> out;
    for (auto v : values) {
      const auto n = Parse<uint64_t>(v);
      Require(n.has_value(), file_, where_,
              "expected non-negative integers, got '" + std::string(v) + "'");
      out.push_back(*n);
    }
    return out;
  }
  uint64_t Integer(const std::vector<std::string_view>& values) const {
    Require(values.size() == 1, file_, where_, "expected one value");
    return Integers(values)[0];
  }
  std::array<double, 7> Viewpoint(const std::vector<std::string_view>& values) const {
    Require(values.size() == 7, file_, where_, "expected 7 numbers 'tx ty tz qw qx qy qz'");
    std::array<double, 7> out{};
    for (size_t i = 0; i < 7; ++i) {
      const auto d = Parse<double>(values[i]);
      Require(d.has_value() && std::isfinite(*d), file_, where_,
              "expected finite numbers, got '" + std::string(values[i]) + "'");
      out[i] = *d;
    }
    return out;
  }

  std::string file_;
  std::string where_;
  std::set<std::string> seen_;  // keys read so far
};

Transform ViewpointTransform(const std::array<double, 7>& v, const std::string& file) {
  Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
  // PCL writes 6 significant digits; anything that far from unit is not a rotation.
  Require(std::abs(q.norm() - 1) < 1e-3, file, "VIEWPOINT", "qw qx qy qz is not a unit quaternion");
  return MakeTransform({v[0], v[1], v[2]}, q);
}

// Checks the header's field lists and locates each of our fields in the point record.
class FieldTable {
 public:
  FieldTable(const Header& h, const std::string& file) : h_(h), file_(file) {
    const size_t n = h.names.size();
    Require(n > 0, file, "FIELDS", "missing or empty");
    Require(h.types.size() == n, file, "TYPE",
            "expected one value per field (" + std::to_string(n) + ")");
    Require(h.sizes.size() == n, file, "SIZE",
            "expected one value per field (" + std::to_string(n) + ")");
    Require(h.counts.empty() || h.counts.size() == n, file, "COUNT",
            "expected one value per field (" + std::to_string(n) + ")");
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = 0; j < i; ++j) {
        Require(h.names[i] != h.names[j], file, "FIELDS", "'" + h.names[i] + "' appears twice");
      }
      const uint64_t count = h.counts.empty() ? 1 : h.counts[i];
      Require(h.sizes[i] >= 1 && h.sizes[i] <= 8 && count >= 1 && count <= 4096, file,
              "field '" + h.names[i] + "'", "SIZE must be 1..8 and COUNT 1..4096");
      offsets_.push_back(stride_);
      stride_ += h.sizes[i] * count;
    }
    Require(stride_ <= kMaxRecord, file, "FIELDS", "a point takes more than 64 KiB");
  }

  size_t stride() const { return stride_; }

  // Locates a required field, checking TYPE (any of `types`), SIZE 4 and COUNT 1.
  Located Find(const char* name, std::string_view types) const {
    const Located f = Lookup(name, types);
    Require(f.present, file_, "fields", std::string("missing '") + name + "'");
    return f;
  }
  // The same for an optional field.
  Located Lookup(const char* name, std::string_view types) const {
    for (size_t i = 0; i < h_.names.size(); ++i) {
      if (h_.names[i] != name) continue;
      const uint64_t count = h_.counts.empty() ? 1 : h_.counts[i];
      Require(h_.types[i].size() == 1 && types.find(h_.types[i][0]) != std::string_view::npos &&
                  h_.sizes[i] == 4 && count == 1,
              file_, std::string("field '") + name + "'",
              "expected TYPE " + std::string(types.substr(0, 1)) + " SIZE 4 COUNT 1, got TYPE " +
                  h_.types[i] + " SIZE " + std::to_string(h_.sizes[i]) + " COUNT " +
                  std::to_string(count));
      return {offsets_[i], true};
    }
    return {};
  }

 private:
  const Header& h_;
  const std::string& file_;
  std::vector<size_t> offsets_;
  size_t stride_ = 0;
};

template <typename T>
T Get(const char* at) {
  T value;
  std::memcpy(&value, at, sizeof(T));
  return value;
}

// Our fields in the point record.
struct Layout {
  std::array<Located, pcd::kBaseFields.size()> base{};
  std::array<Located, pcd::kTopkFields.size()> topk{};
  bool has_topk = false;
  size_t stride = 0;  // bytes of one point, all fields
};

Layout Locate(const FieldTable& table) {
  Layout l;
  for (size_t i = 0; i < l.base.size(); ++i) {
    const pcd::FieldSpec& f = pcd::kBaseFields[i];
    // rgb may be written as U (0xAARRGGBB) by some tools; its bytes are the same.
    l.base[i] =
        table.Find(f.name, std::string_view(f.name) == "rgb" ? "FU" : std::string(1, f.type));
  }
  for (size_t i = 0; i < l.topk.size(); ++i) {
    l.topk[i] = table.Lookup(pcd::kTopkFields[i].name, std::string(1, pcd::kTopkFields[i].type));
    l.has_topk = l.has_topk || l.topk[i].present;
  }
  if (l.has_topk) {
    for (const pcd::FieldSpec& f : pcd::kTopkFields) table.Find(f.name, std::string(1, f.type));
  }
  l.stride = table.stride();
  return l;
}

// Fills `p` from one point, `at(offset)` pointing at its value of the field at record offset
// `offset`. False when a value is out of range: checked per point but reported (BadPoint) only on
// failure, so the loops stay branch-light.
template <typename At>
bool Decode(const Layout& l, At at, AnnotatedPoint& p) {
  p.p_W = {Get<float>(at(l.base[0].offset)), Get<float>(at(l.base[1].offset)),
           Get<float>(at(l.base[2].offset))};
  p.label = Get<uint32_t>(at(l.base[4].offset));
  p.confidence = Get<float>(at(l.base[5].offset));
  for (size_t k = 0; k < p.label_alt.size(); ++k) {  // zero without top-k (reused points)
    p.label_alt[k] = l.has_topk ? Get<uint32_t>(at(l.topk[2 * k].offset)) : 0;
    p.confidence_alt[k] = l.has_topk ? Get<float>(at(l.topk[2 * k + 1].offset)) : 0;
  }
  bool ok = p.p_W.allFinite() && p.confidence >= 0 && p.confidence <= 1;
  for (float c : p.confidence_alt) ok = ok && c >= 0 && c <= 1;
  return ok;
}

[[noreturn]] void BadPoint(const AnnotatedPoint& p, size_t i, const std::string& file) {
  const std::string where = "point " + std::to_string(i) + " ";
  Require(p.p_W.allFinite(), file, where + "x y z", "not finite");
  Require(p.confidence >= 0 && p.confidence <= 1, file, where + "confidence", "expected 0..1");
  throw Error(file, where + "confidence_2 confidence_3", "expected 0..1");
}

// DATA binary: one record per point, streamed through the reader's block.
void ReadRecords(pcd::BlockReader& reader, const Layout& l, uint64_t n, size_t available,
                 const std::string& file, AnnotatedCloud& cloud) {
  const size_t stride = l.stride;
  Require(n <= available / stride, file, "DATA",
          "truncated: " + std::to_string(n) + " points of " + std::to_string(stride) +
              " bytes need more than the " + std::to_string(available) + " after the header");
  // Bytes after the last point are ignored: PCL's binary writer pads files to whole pages.
  cloud.points.resize(n);
  for (size_t i = 0; i < n; ++i) {
    if (reader.pending().size() < stride) {
      // Only a file changed while being read gets here: the size was checked above.
      Require(reader.Fill() && reader.pending().size() >= stride, file, "DATA",
              "truncated while reading");
    }
    const char* record = reader.pending().data();
    reader.Consume(stride);
    auto at = [record](size_t offset) { return record + offset; };
    if (!Decode(l, at, cloud.points[i])) BadPoint(cloud.points[i], i, file);
  }
}

std::string LzfFailure(unsigned decompressed, uint32_t expected, int error) {
  const std::string bytes = std::to_string(expected);
  if (decompressed != 0) {
    return "LZF data decompresses to " + std::to_string(decompressed) + " bytes, expected " + bytes;
  }
  if (error == E2BIG) return "LZF data decompresses to more than the " + bytes + " bytes expected";
  return "LZF data is corrupt (lzf_decompress failed)";
}

// DATA binary_compressed (PCL's): uint32 compressed size, uint32 uncompressed size, then the LZF
// bytes of all points field by field (all values of field 1, then of field 2, ...).
void ReadColumns(pcd::BlockReader& reader, const Layout& l, uint64_t n, size_t available,
                 const std::string& file, AnnotatedCloud& cloud) {
  std::array<char, 8> sizes{};
  Require(available >= sizes.size() && reader.Read(sizes.data(), sizes.size()), file, "DATA",
          "truncated: binary_compressed needs 8 bytes of sizes, the file has " +
              std::to_string(available) + " after the header");
  const auto compressed = Get<uint32_t>(sizes.data());
  const auto uncompressed = Get<uint32_t>(sizes.data() + 4);
  Require(compressed <= available - sizes.size(), file, "DATA",
          "compressed size " + std::to_string(compressed) + " is larger than the " +
              std::to_string(available - sizes.size()) + " bytes after it");
  Require(uncompressed % l.stride == 0 && uncompressed / l.stride == n, file, "DATA",
          "uncompressed size is " + std::to_string(uncompressed) + " bytes, expected " +
              std::to_string(n) + " points of " + std::to_string(l.stride) + " bytes");
  // An LZF token yields at most 88 bytes per byte (a 3-byte back reference of 264): a size beyond
  // that is no LZF stream, and must not be allocated (tests/fuzz: 10 bytes asked for 2.4 GB).
  Require(uint64_t{uncompressed} <= uint64_t{compressed} * kLzfMaxRatio, file, "DATA",
          "uncompressed size " + std::to_string(uncompressed) + " cannot come from " +
              std::to_string(compressed) + " bytes of LZF (at most " +
              std::to_string(kLzfMaxRatio) + "x as many)");
  if (n == 0) {  // lzf_decompress would read a byte even of empty input
    cloud.points.clear();
    return;
  }
  // Fresh buffers per call are as fast as kept ones once glibc has raised its mmap threshold
  // (after the first frame): later frames get the same mapped memory back, and
  // make_unique_for_overwrite does not clear it.
  const auto packed = std::make_unique_for_overwrite<char[]>(compressed);
  Require(reader.Read(packed.get(), compressed), file, "DATA", "truncated while reading");
  const auto raw = std::make_unique_for_overwrite<char[]>(uncompressed);
  errno = 0;
  const unsigned decompressed =
      compressed == 0 ? 0 : lzf_decompress(packed.get(), compressed, raw.get(), uncompressed);
  Require(decompressed == uncompressed, file, "DATA",
          LzfFailure(decompressed, uncompressed, errno));
  // A field at record offset o starts at o × n in the columns (every earlier field has n values).
  const char* columns = raw.get();
  cloud.points.resize(n);
  for (size_t i = 0; i < n; ++i) {
    auto at = [columns, n, i](size_t offset) { return columns + offset * n + 4 * i; };
    if (!Decode(l, at, cloud.points[i])) BadPoint(cloud.points[i], i, file);
  }
}

}  // namespace

AnnotatedCloud ReadCloud(const fs::path& path) {
  AnnotatedCloud cloud;
  ReadCloud(path, cloud);
  return cloud;
}

void ReadCloud(const fs::path& path, AnnotatedCloud& cloud) {
  const std::string file = path.string();
  pcd::BlockReader reader(path);
  // The header must fit the first block (ours is ~300 bytes).
  const Header h = HeaderReader(file).Read(reader.pending());
  reader.Consume(h.data_begin);
  const FieldTable table(h, file);
  Require(h.width && h.height && h.points, file, "header", "needs WIDTH, HEIGHT and POINTS");
  uint64_t width_height = 0;
  Require(!__builtin_mul_overflow(*h.width, *h.height, &width_height), file, "WIDTH",
          "WIDTH × HEIGHT overflows 64 bits");
  Require(*h.points == width_height, file, "POINTS",
          "expected WIDTH × HEIGHT = " + std::to_string(width_height) + ", got " +
              std::to_string(*h.points));
  // Ray casting starts at the viewpoint: a cloud without one cannot be fused.
  Require(h.viewpoint.has_value(), file, "VIEWPOINT", "missing (the sensor origin is required)");
  const bool compressed = h.data == "binary_compressed";
  Require(compressed || h.data == "binary", file, "DATA",
          "expected binary or binary_compressed, got '" + h.data +
              "' (convert with pcl_convert_pcd_ascii_binary)");
  const Layout layout = Locate(table);

  cloud.T_W_C = ViewpointTransform(*h.viewpoint, file);
  cloud.has_topk = layout.has_topk;
  const size_t available = reader.file_size() - h.data_begin;
  if (compressed) {
    ReadColumns(reader, layout, *h.points, available, file, cloud);
  } else {
    ReadRecords(reader, layout, *h.points, available, file, cloud);
  }
}

}  // namespace semexp::io
