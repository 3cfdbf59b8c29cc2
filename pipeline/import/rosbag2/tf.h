#pragma once

// A TF tree from /tf and /tf_static, queried offline at any stamp: each edge parent → child is
// interpolated at the stamp on its own (dynamic) or holds for all time (static), and a query
// composes the edges through the two frames' common ancestor.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/core/pose.h"
#include "pipeline/import/poses.h"
#include "pipeline/import/rosbag2/messages.h"

namespace semexp::import::rosbag2 {

// "/map" and "map" are the same frame (tf2 drops the leading slash).
std::string NormalizeFrame(const std::string& frame);

class TfBuffer {
 public:
  // Adds one transform. Throws Error(source) when a frame gets a second parent or mixes static
  // and dynamic transforms.
  void Add(const TransformMsg& tf, bool is_static, const MessageSource& source);

  // T_parent_child at `stamp_ns`; nullopt when an edge on the way has no samples around the
  // stamp (or they are more than max_gap_s apart) or the frames are not connected.
  std::optional<Transform> Lookup(const std::string& parent, const std::string& child,
                                  int64_t stamp_ns, double max_gap_s) const;

  bool HasFrame(const std::string& frame) const;
  // Every edge as "parent -> child (static|N samples)", for messages.
  std::string Describe() const;

 private:
  struct Edge {
    std::string parent;
    bool is_static = false;
    Transform T_parent_child = Transform::Identity();  // static edges
    mutable std::vector<StampedPose> samples;          // dynamic edges, sorted lazily
    mutable bool sorted = true;
  };
  // Frames from `frame` up to its root, `frame` first.
  std::vector<std::string> PathToRoot(const std::string& frame) const;
  std::optional<Transform> EdgeAt(const Edge& edge, double stamp_s, double max_gap_s) const;

  std::map<std::string, Edge> edges_;  // by child frame
};

}  // namespace semexp::import::rosbag2
