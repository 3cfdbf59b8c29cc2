// PCD (v0.7) writing for annotated clouds (schemas/cloud.md), DATA binary or binary_compressed.
// By hand rather than through pcl::PCDWriter, which prints VIEWPOINT with 6 significant digits:
// the sensor origin would not survive a round trip. tests/cloud checks that PCL and pcl_pcd2ply
// read these files.
#include <liblzf/lzf.h>

#include <array>
#include <bit>
#include <charconv>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/io/block_file.h"
#include "pipeline/io/pcd.h"
#include "pipeline/io/pcd_format.h"
#include "pipeline/io/run_layout.h"

namespace semexp::io {

using cloud::AnnotatedCloud;
using cloud::AnnotatedPoint;
namespace {

using pcd::FieldSpec;
using pcd::kBaseFields;
using pcd::kTopkFields;

// One point's field values as stored (every field is 4 bytes), in file order.
using Words = std::array<uint32_t, kBaseFields.size() + kTopkFields.size()>;

// PCL's PointXYZRGB packing: 0xAARRGGBB in a 4-byte field, alpha 255 as PCL's constructors set it.
uint32_t PackRgb(const Rgb& c) {
  return 0xFF000000U | (uint32_t{c[0]} << 16) | (uint32_t{c[1]} << 8) | uint32_t{c[2]};
}

// Shortest text that reads back as the same double; "0" rather than "-0".
std::string Number(double value) {
  std::array<char, 32> buf{};
  const auto result = std::to_chars(buf.data(), buf.data() + buf.size(), value + 0.0);
  return {buf.data(), result.ptr};
}

size_t FieldCount(const AnnotatedCloud& cloud) {
  return kBaseFields.size() + (cloud.has_topk ? kTopkFields.size() : 0);
}

std::string Header(const AnnotatedCloud& cloud, const std::string& file, PcdData data) {
  std::string names, sizes, types, counts;
  auto add_field = [&](const FieldSpec& f) {
    names += std::string(" ") + f.name;
    sizes += " 4";
    types += std::string(" ") + f.type;
    counts += " 1";
  };
  for (const FieldSpec& f : kBaseFields) add_field(f);
  if (cloud.has_topk) {
    for (const FieldSpec& f : kTopkFields) add_field(f);
  }
  const std::string n = std::to_string(cloud.points.size());

  const Eigen::Vector3d t = cloud.T_W_C.translation();
  Eigen::Quaterniond q(cloud.T_W_C.rotation());
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1;  // one of the two equal quaternions, always the same
  Require(t.allFinite() && q.coeffs().allFinite(), file, "VIEWPOINT", "pose is not finite");
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS" + names + "\nSIZE" +
         sizes + "\nTYPE" + types + "\nCOUNT" + counts + "\nWIDTH " + n + "\nHEIGHT 1\nVIEWPOINT " +
         Number(t.x()) + " " + Number(t.y()) + " " + Number(t.z()) + " " + Number(q.w()) + " " +
         Number(q.x()) + " " + Number(q.y()) + " " + Number(q.z()) + "\nPOINTS " + n + "\nDATA " +
         (data == PcdData::kBinary ? "binary" : "binary_compressed") + "\n";
}

// Checks each point and gives its field values. Messages are built only on failure: this runs
// for every point.
class Encoder {
 public:
  Encoder(const std::string& file, const LabelSet& labels, const std::vector<uint32_t>& colors,
          bool topk)
      : file_(file), labels_(labels), colors_(colors), topk_(topk) {}

  void operator()(const AnnotatedPoint& p, size_t i, Words& out) const {
    if (!p.p_W.allFinite()) {
      throw Error(file_, "point " + std::to_string(i) + " x y z", "not finite");
    }
    CheckLabel(p.label, i, "label");
    CheckConfidence(p.confidence, i, "confidence");
    out[0] = std::bit_cast<uint32_t>(p.p_W.x());
    out[1] = std::bit_cast<uint32_t>(p.p_W.y());
    out[2] = std::bit_cast<uint32_t>(p.p_W.z());
    out[3] = colors_[p.label];
    out[4] = p.label;
    out[5] = std::bit_cast<uint32_t>(p.confidence);
    if (!topk_) return;
    for (size_t k = 0; k < p.label_alt.size(); ++k) {
      CheckLabel(p.label_alt[k], i, kTopkFields[2 * k].name);
      CheckConfidence(p.confidence_alt[k], i, kTopkFields[2 * k + 1].name);
      out[6 + 2 * k] = p.label_alt[k];
      out[7 + 2 * k] = std::bit_cast<uint32_t>(p.confidence_alt[k]);
    }
  }

 private:
  void CheckLabel(uint32_t label, size_t i, const char* field) const {
    if (label < colors_.size()) return;
    throw Error(file_, "point " + std::to_string(i) + " " + field,
                "class id + 1 = " + std::to_string(label) + " is not in label set '" +
                    labels_.name() + "' (" + std::to_string(labels_.size()) + " classes)");
  }
  void CheckConfidence(float c, size_t i, const char* field) const {
    if (c >= 0 && c <= 1) return;
    throw Error(file_, "point " + std::to_string(i) + " " + field,
                "expected 0..1, got " + std::to_string(c));
  }

  const std::string& file_;
  const LabelSet& labels_;
  const std::vector<uint32_t>& colors_;
  bool topk_;
};

// DATA binary: one record per point.
void WriteRecords(const AnnotatedCloud& cloud, const Encoder& encode, pcd::AtomicFileWriter& out) {
  const size_t stride = 4 * FieldCount(cloud);
  Words words{};
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    encode(cloud.points[i], i, words);
    std::memcpy(out.Next(stride), words.data(), stride);
  }
}

// DATA binary_compressed, the layout before compression: all values of field 1, then of field 2...
void FillColumns(const AnnotatedCloud& cloud, const Encoder& encode,
                 std::vector<uint32_t>& columns) {
  const size_t n = cloud.points.size();
  const size_t fields = FieldCount(cloud);
  columns.resize(fields * n);  // grows once, then reused
  Words words{};
  for (size_t i = 0; i < n; ++i) {
    encode(cloud.points[i], i, words);
    for (size_t f = 0; f < fields; ++f) columns[f * n + i] = words[f];
  }
}

// PCL's binary_compressed payload: uint32 compressed size, uint32 uncompressed size, LZF bytes.
// lzf_compress is a function of its input alone (its hash table starts uninitialised, but an entry
// is used only after its bytes compared equal, and every first occurrence of 3 bytes is entered),
// so the same cloud gives the same bytes; tests/cloud checks this after writing other clouds.
std::string_view Compress(const std::vector<uint32_t>& columns, std::vector<char>& packed,
                          const std::string& file) {
  const size_t size = columns.size() * sizeof(uint32_t);
  // LZF adds at most one byte per 32 literals, plus a few at the end.
  const size_t bound = size + size / 32 + 64;
  Require(bound <= std::numeric_limits<uint32_t>::max(), file, "DATA",
          "binary_compressed holds at most 4 GiB of points (" + std::to_string(size) +
              " bytes): write binary");
  packed.resize(8 + bound);
  uint32_t compressed = 0;
  if (size > 0) {  // lzf_compress returns 0 for empty input as it does on failure
    compressed = lzf_compress(columns.data(), static_cast<unsigned>(size), packed.data() + 8,
                              static_cast<unsigned>(bound));
    Require(compressed > 0, file, "DATA", "LZF compression failed");
  }
  const auto uncompressed = static_cast<uint32_t>(size);
  std::memcpy(packed.data(), &compressed, 4);
  std::memcpy(packed.data() + 4, &uncompressed, 4);
  return {packed.data(), 8 + size_t{compressed}};
}

}  // namespace

CloudWriter::CloudWriter(const LabelSet& labels, PcdData data)
    : labels_(labels), data_(data), colors_(labels.size() + 1, PackRgb({255, 255, 255})) {
  for (size_t id = 0; id < labels.size(); ++id) colors_[id + 1] = PackRgb(labels.at(id).color);
}

void CloudWriter::Write(const fs::path& path, const AnnotatedCloud& cloud) {
  const std::string file = path.string();
  const std::string header = Header(cloud, file, data_);
  const Encoder encode(file, labels_, colors_, cloud.has_topk);
  if (data_ == PcdData::kBinaryCompressed) FillColumns(cloud, encode, columns_);
  pcd::AtomicFileWriter out(path);
  out.Append(header);
  if (data_ == PcdData::kBinary) {
    WriteRecords(cloud, encode, out);
  } else {
    out.Append(Compress(columns_, packed_, file));
  }
  out.Commit();
}

void WriteCloud(const fs::path& path, const AnnotatedCloud& cloud, const LabelSet& labels,
                PcdData data) {
  CloudWriter(labels, data).Write(path, cloud);
}

fs::path CloudPath(const fs::path& run_dir, const std::string& timestamp) {
  return RunLayout(run_dir).cloud(timestamp);
}

}  // namespace semexp::io
