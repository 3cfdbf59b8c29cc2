#include "pipeline/import/rosbag2/tf.h"

#include <algorithm>
#include <set>

#include "pipeline/core/error.h"

namespace semexp::import::rosbag2 {

std::string NormalizeFrame(const std::string& frame) {
  return !frame.empty() && frame[0] == '/' ? frame.substr(1) : frame;
}

void TfBuffer::Add(const TransformMsg& tf, bool is_static, const MessageSource& source) {
  const std::string parent = NormalizeFrame(tf.header.frame_id);
  const std::string child = NormalizeFrame(tf.child_frame_id);
  Require(!parent.empty() && !child.empty() && parent != child, source.file, source.field,
          "transform needs distinct non-empty frames (got '" + parent + "' -> '" + child + "')");
  auto [it, inserted] = edges_.try_emplace(child);
  Edge& edge = it->second;
  if (inserted) {
    edge.parent = parent;
    edge.is_static = is_static;
  }
  Require(edge.parent == parent, source.file, source.field,
          "frame '" + child + "' has two parents: '" + edge.parent + "' and '" + parent + "'");
  Require(edge.is_static == is_static, source.file, source.field,
          "edge '" + parent + "' -> '" + child + "' is published both static and dynamic");
  if (is_static) {
    edge.T_parent_child = tf.T_parent_child;  // the latest latched value holds
  } else {
    const double stamp = static_cast<double>(tf.header.stamp_ns) * 1e-9;
    if (!edge.samples.empty() && stamp <= edge.samples.back().stamp) edge.sorted = false;
    edge.samples.push_back({stamp, tf.T_parent_child});
  }
}

bool TfBuffer::HasFrame(const std::string& frame) const {
  const std::string f = NormalizeFrame(frame);
  if (edges_.count(f)) return true;
  for (const auto& [child, edge] : edges_) {
    if (edge.parent == f) return true;
  }
  return false;
}

std::string TfBuffer::Describe() const {
  if (edges_.empty()) return "(no transforms)";
  std::string text;
  for (const auto& [child, edge] : edges_) {
    if (!text.empty()) text += ", ";
    text += edge.parent + " -> " + child + " (" +
            (edge.is_static ? std::string("static")
                            : std::to_string(edge.samples.size()) + " samples") +
            ")";
  }
  return text;
}

std::vector<std::string> TfBuffer::PathToRoot(const std::string& frame) const {
  std::vector<std::string> path{frame};
  // A tree has at most edges_.size() edges on any path; more means a cycle.
  for (size_t i = 0; i <= edges_.size(); ++i) {
    const auto it = edges_.find(path.back());
    if (it == edges_.end()) return path;
    path.push_back(it->second.parent);
  }
  throw Error("", "tf", "the TF tree has a cycle through '" + frame + "'");
}

std::optional<Transform> TfBuffer::EdgeAt(const Edge& edge, double stamp_s,
                                          double max_gap_s) const {
  if (edge.is_static) return edge.T_parent_child;
  if (!edge.sorted) {
    // Repeated stamps keep the last value, as a TF listener's cache does.
    std::stable_sort(edge.samples.begin(), edge.samples.end(),
                     [](const StampedPose& a, const StampedPose& b) { return a.stamp < b.stamp; });
    std::vector<StampedPose> unique;
    for (const StampedPose& s : edge.samples) {
      if (!unique.empty() && unique.back().stamp == s.stamp) {
        unique.back() = s;
      } else {
        unique.push_back(s);
      }
    }
    edge.samples = std::move(unique);
    edge.sorted = true;
  }
  return InterpolatePose(edge.samples, stamp_s, max_gap_s);
}

std::optional<Transform> TfBuffer::Lookup(const std::string& parent_frame,
                                          const std::string& child_frame, int64_t stamp_ns,
                                          double max_gap_s) const {
  const std::string parent = NormalizeFrame(parent_frame);
  const std::string child = NormalizeFrame(child_frame);
  const std::vector<std::string> up_child = PathToRoot(child);
  const std::vector<std::string> up_parent = PathToRoot(parent);
  const std::set<std::string> parent_side(up_parent.begin(), up_parent.end());
  const auto common = std::find_if(up_child.begin(), up_child.end(),
                                   [&](const std::string& f) { return parent_side.count(f); });
  if (common == up_child.end()) return std::nullopt;  // different trees
  const double stamp = static_cast<double>(stamp_ns) * 1e-9;
  // T_ancestor_frame by composing the edges from `frame` up to the ancestor.
  const auto up_to = [&](const std::string& frame) -> std::optional<Transform> {
    Transform T = Transform::Identity();
    for (std::string f = frame; f != *common;) {
      const Edge& edge = edges_.at(f);
      const std::optional<Transform> T_p_f = EdgeAt(edge, stamp, max_gap_s);
      if (!T_p_f) return std::nullopt;
      T = *T_p_f * T;
      f = edge.parent;
    }
    return T;
  };
  const std::optional<Transform> T_a_child = up_to(child);
  const std::optional<Transform> T_a_parent = up_to(parent);
  if (!T_a_child || !T_a_parent) return std::nullopt;
  return T_a_parent->inverse() * *T_a_child;
}

}  // namespace semexp::import::rosbag2
