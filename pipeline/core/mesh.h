#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace semexp {

// A triangle soup with per-vertex attributes, ready for the renderer: three consecutive vertices
// make one triangle. Positions and normals are in the world frame.
struct TriangleSoup {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;
  std::vector<Eigen::Matrix<uint8_t, 3, 1>> colors;  // rendered RGB
  std::vector<uint16_t> labels;                      // class id + 1, 0 = none
  std::vector<uint16_t> instances;                   // instance id, 0 = none

  size_t size() const { return positions.size(); }
  size_t triangles() const { return positions.size() / 3; }
  void Append(const TriangleSoup& other);
};

inline void TriangleSoup::Append(const TriangleSoup& other) {
  positions.insert(positions.end(), other.positions.begin(), other.positions.end());
  normals.insert(normals.end(), other.normals.begin(), other.normals.end());
  colors.insert(colors.end(), other.colors.begin(), other.colors.end());
  labels.insert(labels.end(), other.labels.begin(), other.labels.end());
  instances.insert(instances.end(), other.instances.begin(), other.instances.end());
}

}  // namespace semexp
