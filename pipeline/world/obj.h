#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <vector>

namespace semexp::world {

// Reads the geometry of a Wavefront OBJ (v and f records; polygons fan-triangulated, negative
// indices allowed; everything else ignored), scaling vertices per axis. Throws Error naming the
// file and line.
void LoadObj(const std::filesystem::path& path, const Eigen::Vector3d& scale,
             std::vector<Eigen::Vector3d>& vertices, std::vector<Eigen::Vector3i>& triangles);

}  // namespace semexp::world
