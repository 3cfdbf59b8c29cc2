// Solid tests and triangulation of world parts.
#include <cmath>
#include <numbers>

#include "pipeline/world/world.h"

namespace semexp::world {
namespace {

// Ray parity along +x in the part frame (Möller–Trumbore); meshes should be closed.
bool InsideMesh(const Part& part, const Eigen::Vector3d& p) {
  const Eigen::Vector3d dir(1.0, 1e-7, 2e-7);  // skewed to avoid hitting edges exactly
  int crossings = 0;
  for (const auto& tri : part.mesh_triangles) {
    const Eigen::Vector3d& a = part.mesh_vertices[static_cast<size_t>(tri[0])];
    const Eigen::Vector3d e1 = part.mesh_vertices[static_cast<size_t>(tri[1])] - a;
    const Eigen::Vector3d e2 = part.mesh_vertices[static_cast<size_t>(tri[2])] - a;
    const Eigen::Vector3d h = dir.cross(e2);
    const double det = e1.dot(h);
    if (std::abs(det) < 1e-12) continue;
    const Eigen::Vector3d s = p - a;
    const double u = s.dot(h) / det;
    if (u < 0 || u > 1) continue;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = dir.dot(q) / det;
    if (v < 0 || u + v > 1) continue;
    if (e2.dot(q) / det > 0) ++crossings;
  }
  return crossings % 2 == 1;
}

struct SoupBuilder {
  TriangleSoup soup;
  const Part* part = nullptr;
  uint16_t label = 0;
  uint16_t instance = 0;

  // A vertex given in the part frame.
  void Vertex(const Eigen::Vector3d& p_P, const Eigen::Vector3d& n_P) {
    soup.positions.push_back((part->T_W_P * p_P).cast<float>());
    soup.normals.push_back((part->T_W_P.linear() * n_P).normalized().cast<float>());
    soup.colors.emplace_back(part->color[0], part->color[1], part->color[2]);
    soup.labels.push_back(label);
    soup.instances.push_back(instance);
  }
  void FlatTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    Vertex(a, n);
    Vertex(b, n);
    Vertex(c, n);
  }
};

void AddBox(SoupBuilder& b, const Eigen::Vector3d& size) {
  const Eigen::Vector3d h = 0.5 * size;
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {-1, 1}) {
      const int u = (axis + 1) % 3;
      const int v = (axis + 2) % 3;
      auto corner = [&](double su, double sv) {
        Eigen::Vector3d p;
        p[axis] = sign * h[axis];
        p[u] = su * h[u];
        p[v] = sv * h[v];
        return p;
      };
      // Counter-clockwise seen from outside: u × v = +axis, so flip the order for sign < 0.
      const Eigen::Vector3d p00 = corner(-1, -1), p10 = corner(1, -1), p11 = corner(1, 1),
                            p01 = corner(-1, 1);
      if (sign > 0) {
        b.FlatTriangle(p00, p10, p11);
        b.FlatTriangle(p00, p11, p01);
      } else {
        b.FlatTriangle(p00, p11, p10);
        b.FlatTriangle(p00, p01, p11);
      }
    }
  }
}

void AddCylinder(SoupBuilder& b, double r, double height, int segments) {
  const double hz = 0.5 * height;
  for (int i = 0; i < segments; ++i) {
    const double a0 = 2 * std::numbers::pi * i / segments;
    const double a1 = 2 * std::numbers::pi * (i + 1) / segments;
    const Eigen::Vector3d n0(std::cos(a0), std::sin(a0), 0), n1(std::cos(a1), std::sin(a1), 0);
    const Eigen::Vector3d lo0 = r * n0 - Eigen::Vector3d(0, 0, hz),
                          lo1 = r * n1 - Eigen::Vector3d(0, 0, hz);
    const Eigen::Vector3d hi0 = lo0 + Eigen::Vector3d(0, 0, height),
                          hi1 = lo1 + Eigen::Vector3d(0, 0, height);
    b.Vertex(lo0, n0), b.Vertex(lo1, n1), b.Vertex(hi1, n1);
    b.Vertex(lo0, n0), b.Vertex(hi1, n1), b.Vertex(hi0, n0);
    b.FlatTriangle({0, 0, hz}, hi0, hi1);
    b.FlatTriangle({0, 0, -hz}, lo1, lo0);
  }
}

void AddSphere(SoupBuilder& b, double r, int segments) {
  const int rings = std::max(4, segments / 2);
  auto point = [&](int ring, int seg) {
    const double theta = std::numbers::pi * ring / rings;  // from +z
    const double phi = 2 * std::numbers::pi * seg / segments;
    return Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                           std::cos(theta));
  };
  for (int ring = 0; ring < rings; ++ring) {
    for (int seg = 0; seg < segments; ++seg) {
      const Eigen::Vector3d a = point(ring, seg), bb = point(ring + 1, seg),
                            c = point(ring + 1, seg + 1), d = point(ring, seg + 1);
      if (ring > 0) b.Vertex(r * a, a), b.Vertex(r * bb, bb), b.Vertex(r * d, d);
      if (ring < rings - 1) b.Vertex(r * bb, bb), b.Vertex(r * c, c), b.Vertex(r * d, d);
    }
  }
}

}  // namespace

bool Part::Contains(const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d p = T_W_P.inverse() * p_W;
  switch (shape) {
    case Shape::kBox:
      return (p.cwiseAbs().array() <= 0.5 * size.array()).all();
    case Shape::kCylinder:
      return std::abs(p.z()) <= 0.5 * height && p.head<2>().squaredNorm() <= radius * radius;
    case Shape::kSphere:
      return p.squaredNorm() <= radius * radius;
    case Shape::kMesh:
      return InsideMesh(*this, p);
  }
  return false;
}

Aabb Part::Bounds() const {
  Aabb box;
  auto add_local_box = [&](const Eigen::Vector3d& h) {
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d corner((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                                   (i & 4) ? h.z() : -h.z());
      box.Extend(T_W_P * corner);
    }
  };
  switch (shape) {
    case Shape::kBox:
      add_local_box(0.5 * size);
      break;
    case Shape::kCylinder:
      add_local_box({radius, radius, 0.5 * height});
      break;
    case Shape::kSphere:
      add_local_box(Eigen::Vector3d::Constant(radius));
      break;
    case Shape::kMesh:
      for (const auto& v : mesh_vertices) box.Extend(T_W_P * v);
      break;
  }
  return box;
}

TriangleSoup Triangulate(const World& world, int segments) {
  SoupBuilder b;
  for (const auto& object : world.objects) {
    b.label = static_cast<uint16_t>(object.class_id + 1);
    b.instance = static_cast<uint16_t>(object.instance_id);
    for (const auto& part : object.parts) {
      b.part = &part;
      switch (part.shape) {
        case Shape::kBox:
          AddBox(b, part.size);
          break;
        case Shape::kCylinder:
          AddCylinder(b, part.radius, part.height, segments);
          break;
        case Shape::kSphere:
          AddSphere(b, part.radius, segments);
          break;
        case Shape::kMesh:
          for (const auto& t : part.mesh_triangles) {
            b.FlatTriangle(part.mesh_vertices[static_cast<size_t>(t[0])],
                           part.mesh_vertices[static_cast<size_t>(t[1])],
                           part.mesh_vertices[static_cast<size_t>(t[2])]);
          }
          break;
      }
    }
  }
  return b.soup;
}

}  // namespace semexp::world
