#include "pipeline/render/scene.h"

#include <algorithm>
#include <cmath>

namespace semexp::render {
namespace {

void AppendVertex(TriangleSoup& soup, const Eigen::Vector3d& p, const Eigen::Vector3d& n,
                  const Rgb& color, uint16_t label) {
  soup.positions.push_back(p.cast<float>());
  soup.normals.push_back(n.cast<float>());
  soup.colors.emplace_back(color[0], color[1], color[2]);
  soup.labels.push_back(label);
  soup.instances.push_back(0);
}

void AppendTriangle(TriangleSoup& soup, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                    const Eigen::Vector3d& c, const Eigen::Vector3d& n, const Rgb& color,
                    uint16_t label) {
  AppendVertex(soup, a, n, color, label);
  AppendVertex(soup, b, n, color, label);
  AppendVertex(soup, c, n, color, label);
}

// Two unit vectors completing the unit `d` to an orthonormal basis (d, u, w).
void Perpendiculars(const Eigen::Vector3d& d, Eigen::Vector3d& u, Eigen::Vector3d& w) {
  const Eigen::Vector3d helper =
      std::abs(d.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  u = d.cross(helper).normalized();
  w = d.cross(u);
}

}  // namespace

void AppendBox(TriangleSoup& soup, const Eigen::Vector3d& centre, const Eigen::Matrix3d& axes,
               const Eigen::Vector3d& half, const Rgb& color, uint16_t label) {
  for (int k = 0; k < 3; ++k) {
    const int iu = (k + 1) % 3;
    const int iv = (k + 2) % 3;
    const Eigen::Vector3d eu = axes.col(iu) * half[iu];
    const Eigen::Vector3d ev = axes.col(iv) * half[iv];
    for (const double s : {-1.0, 1.0}) {
      const Eigen::Vector3d n = axes.col(k) * s;
      const Eigen::Vector3d f = centre + n * half[k];
      const Eigen::Vector3d a = f - eu - ev;
      const Eigen::Vector3d b = f + eu - ev;
      const Eigen::Vector3d c = f + eu + ev;
      const Eigen::Vector3d d = f - eu + ev;
      AppendTriangle(soup, a, b, c, n, color, label);
      AppendTriangle(soup, a, c, d, n, color, label);
    }
  }
}

void AppendPyramid(TriangleSoup& soup, const Eigen::Vector3d& base,
                   const Eigen::Vector3d& direction, double length, double half, const Rgb& color) {
  Eigen::Vector3d u;
  Eigen::Vector3d w;
  Perpendiculars(direction, u, w);
  const Eigen::Vector3d apex = base + direction * length;
  const Eigen::Vector3d corners[4] = {base + half * (-u - w), base + half * (u - w),
                                      base + half * (u + w), base + half * (-u + w)};
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d& a = corners[i];
    const Eigen::Vector3d& b = corners[(i + 1) % 4];
    Eigen::Vector3d n = (b - a).cross(apex - a).normalized();
    if (n.dot((a + b) * 0.5 - base) < 0) n = -n;
    AppendTriangle(soup, a, b, apex, n, color, 0);
  }
  AppendTriangle(soup, corners[0], corners[1], corners[2], -direction, color, 0);
  AppendTriangle(soup, corners[0], corners[2], corners[3], -direction, color, 0);
}

TriangleSoup MapSoup(const map::SemanticOcTree& tree, const LabelSet& labels) {
  TriangleSoup soup;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const octomap::point3d c = it.getCoordinate();
    const double h = 0.5 * it.getSize();
    const uint16_t label = it->label;
    const Rgb color =
        label > 0 && labels.Contains(label - 1) ? labels.at(label - 1).color : kUnlabelledColor;
    AppendBox(soup, Eigen::Vector3d(c.x(), c.y(), c.z()), Eigen::Matrix3d::Identity(),
              Eigen::Vector3d::Constant(h), color, label);
  }
  return soup;
}

TriangleSoup PathSoup(const std::vector<Eigen::Vector3d>& points, double thickness,
                      const Rgb& color) {
  TriangleSoup soup;
  for (size_t i = 1; i < points.size(); ++i) {
    const Eigen::Vector3d delta = points[i] - points[i - 1];
    const double length = delta.norm();
    if (length < 1e-9) continue;
    Eigen::Matrix3d axes;
    axes.col(0) = delta / length;
    Eigen::Vector3d u;
    Eigen::Vector3d w;
    Perpendiculars(axes.col(0), u, w);
    axes.col(1) = u;
    axes.col(2) = w;
    // Extended by half the thickness at both ends so that consecutive segments
    // join.
    AppendBox(soup, 0.5 * (points[i] + points[i - 1]), axes,
              Eigen::Vector3d(0.5 * (length + thickness), 0.5 * thickness, 0.5 * thickness), color);
  }
  return soup;
}

TriangleSoup ViewpointSoup(const std::vector<Transform>& poses, double length, double thickness,
                           const Rgb& color) {
  TriangleSoup soup;
  const double shaft = 0.7 * length;
  for (const Transform& T_W_C : poses) {
    const Eigen::Vector3d o = T_W_C.translation();
    const Eigen::Vector3d d = (T_W_C.linear() * Eigen::Vector3d::UnitZ()).normalized();
    Eigen::Matrix3d axes;
    axes.col(0) = d;
    Eigen::Vector3d u;
    Eigen::Vector3d w;
    Perpendiculars(d, u, w);
    axes.col(1) = u;
    axes.col(2) = w;
    AppendBox(soup, o + d * (0.5 * shaft), axes,
              Eigen::Vector3d(0.5 * shaft, 0.5 * thickness, 0.5 * thickness), color);
    AppendPyramid(soup, o + d * shaft, d, length - shaft, 1.5 * thickness, color);
  }
  return soup;
}

}  // namespace semexp::render
