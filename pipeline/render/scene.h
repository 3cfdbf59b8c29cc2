#pragma once

// Triangle soups of the figures' scene parts: map voxels as cubes, the flown
// path as thin boxes and viewpoints as arrows. Pure functions of their inputs
// (same inputs → same soup).
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "pipeline/core/labels.h"
#include "pipeline/core/mesh.h"
#include "pipeline/core/pose.h"
#include "pipeline/map/semantic_octree.h"

namespace semexp::render {

// Colour of occupied voxels without a class (node label 0).
inline constexpr Rgb kUnlabelledColor = {200, 200, 200};

// Appends a box: centre, axes (columns: unit box axes in the world), half
// extents along them; 12 triangles with outward face normals, `label` = class
// id + 1 (0 = none).
void AppendBox(TriangleSoup& soup, const Eigen::Vector3d& centre, const Eigen::Matrix3d& axes,
               const Eigen::Vector3d& half, const Rgb& color, uint16_t label = 0);

// Appends a square pyramid with its base centred at `base`, apex at base +
// length · direction (unit), base half edge `half`: 6 triangles.
void AppendPyramid(TriangleSoup& soup, const Eigen::Vector3d& base,
                   const Eigen::Vector3d& direction, double length, double half, const Rgb& color);

// Every occupied leaf of `tree` as a cube of its size in its class colour (node
// label = class id
// + 1 → labels.at(label - 1).color; 0 or unknown → kUnlabelledColor): 12
// triangles per voxel, in leaf iterator order; vertex labels are the node
// labels.
TriangleSoup MapSoup(const map::SemanticOcTree& tree, const LabelSet& labels);

// The polyline through `points` as boxes of square cross-section `thickness`
// along each segment (zero-length segments are skipped).
TriangleSoup PathSoup(const std::vector<Eigen::Vector3d>& points, double thickness,
                      const Rgb& color);

// One arrow per camera pose along its optical axis T_W_C · (0, 0, 1): a shaft
// of `thickness` for the first 70 % of `length`, then a pyramid tip 3 ×
// thickness wide.
TriangleSoup ViewpointSoup(const std::vector<Transform>& poses, double length, double thickness,
                           const Rgb& color);

}  // namespace semexp::render
