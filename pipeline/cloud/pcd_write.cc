// Binary PCD (v0.7) writing for annotated clouds (schemas/cloud.md). By hand rather than through
// pcl::PCDWriter, which prints VIEWPOINT with 6 significant digits: the sensor origin would not
// survive a round trip. tests/cloud checks that PCL and pcl_pcd2ply read these files.
#include <array>
#include <charconv>
#include <cstring>
#include <string>
#include <vector>

#include "pipeline/cloud/block_file.h"
#include "pipeline/cloud/cloud.h"
#include "pipeline/cloud/pcd_format.h"
#include "pipeline/core/error.h"

namespace semexp::cloud {
namespace {

using pcd::FieldSpec;
using pcd::kBaseFields;
using pcd::kTopkFields;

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

template <typename T>
char* Put(char* out, T value) {
  std::memcpy(out, &value, sizeof(T));
  return out + sizeof(T);
}

}  // namespace

void WriteCloud(const fs::path& path, const AnnotatedCloud& cloud, const LabelSet& labels) {
  const std::string file = path.string();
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
  const size_t stride = 4 * (kBaseFields.size() + (cloud.has_topk ? kTopkFields.size() : 0));
  const std::string n = std::to_string(cloud.points.size());

  const Eigen::Vector3d t = cloud.T_W_C.translation();
  Eigen::Quaterniond q(cloud.T_W_C.rotation());
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1;  // one of the two equal quaternions, always the same
  Require(t.allFinite() && q.coeffs().allFinite(), file, "VIEWPOINT", "pose is not finite");
  const std::string header = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS" +
                             names + "\nSIZE" + sizes + "\nTYPE" + types + "\nCOUNT" + counts +
                             "\nWIDTH " + n + "\nHEIGHT 1\nVIEWPOINT " + Number(t.x()) + " " +
                             Number(t.y()) + " " + Number(t.z()) + " " + Number(q.w()) + " " +
                             Number(q.x()) + " " + Number(q.y()) + " " + Number(q.z()) +
                             "\nPOINTS " + n + "\nDATA binary\n";

  std::vector<uint32_t> colors(labels.size() + 1, PackRgb({255, 255, 255}));
  for (size_t id = 0; id < labels.size(); ++id) colors[id + 1] = PackRgb(labels.at(id).color);
  // Messages are built only on failure: these run for every point.
  auto check_label = [&](uint32_t label, size_t i, const char* field) {
    if (label >= colors.size()) {
      throw Error(file, "point " + std::to_string(i) + " " + field,
                  "class id + 1 = " + std::to_string(label) + " is not in label set '" +
                      labels.name() + "' (" + std::to_string(labels.size()) + " classes)");
    }
  };
  auto check_confidence = [&](float c, size_t i, const char* field) {
    if (!(c >= 0 && c <= 1)) {
      throw Error(file, "point " + std::to_string(i) + " " + field,
                  "expected 0..1, got " + std::to_string(c));
    }
  };
  pcd::AtomicFileWriter writer(path);
  writer.Append(header);
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    const AnnotatedPoint& p = cloud.points[i];
    char* out = writer.Next(stride);
    if (!p.p_W.allFinite())
      throw Error(file, "point " + std::to_string(i) + " x y z", "not finite");
    check_label(p.label, i, "label");
    check_confidence(p.confidence, i, "confidence");
    out = Put(out, p.p_W.x());
    out = Put(out, p.p_W.y());
    out = Put(out, p.p_W.z());
    out = Put(out, colors[p.label]);
    out = Put(out, p.label);
    out = Put(out, p.confidence);
    if (!cloud.has_topk) continue;
    for (size_t k = 0; k < p.label_alt.size(); ++k) {
      check_label(p.label_alt[k], i, kTopkFields[2 * k].name);
      check_confidence(p.confidence_alt[k], i, kTopkFields[2 * k + 1].name);
      out = Put(out, p.label_alt[k]);
      out = Put(out, p.confidence_alt[k]);
    }
  }
  writer.Commit();
}

}  // namespace semexp::cloud
