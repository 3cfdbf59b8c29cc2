#include "pipeline/world/obj.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "pipeline/core/error.h"

namespace semexp::world {

void LoadObj(const std::filesystem::path& path, const Eigen::Vector3d& scale,
             std::vector<Eigen::Vector3d>& vertices, std::vector<Eigen::Vector3i>& triangles) {
  const std::string file = path.string();
  std::ifstream in(path);
  Require(in.good(), file, "", "cannot open mesh");
  vertices.clear();
  triangles.clear();
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    std::istringstream ss(line);
    std::string tag;
    if (!(ss >> tag)) continue;
    const std::string where = "line " + std::to_string(line_no);
    if (tag == "v") {
      Eigen::Vector3d v;
      Require(static_cast<bool>(ss >> v.x() >> v.y() >> v.z()) && v.allFinite(), file, where,
              "expected 'v x y z'");
      vertices.push_back(v.cwiseProduct(scale));
    } else if (tag == "f") {
      std::vector<int> face;
      for (std::string token; ss >> token;) {
        int index = 0;
        try {
          index = std::stoi(token.substr(0, token.find('/')));
        } catch (const std::exception&) {
          throw Error(file, where, "bad face index '" + token + "'");
        }
        const int n = static_cast<int>(vertices.size());
        const int resolved = index < 0 ? n + index : index - 1;
        Require(index != 0 && resolved >= 0 && resolved < n, file, where,
                "face index " + token + " out of range");
        face.push_back(resolved);
      }
      Require(face.size() >= 3, file, where, "a face needs at least 3 vertices");
      for (size_t k = 1; k + 1 < face.size(); ++k)
        triangles.emplace_back(face[0], face[k], face[k + 1]);
    }
  }
  Require(!triangles.empty(), file, "", "mesh has no faces");
}

}  // namespace semexp::world
