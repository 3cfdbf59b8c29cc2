// The figures' scene builder and framing: map voxels as cubes, a rendered voxel
// against analytic depth and colour, framing keeping the box in view.
#include "pipeline/stages/render.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/core/labels.h"
#include "pipeline/map/semantic_octree.h"
#include "pipeline/render/renderer.h"
#include "pipeline/render/scene.h"
#include "pipeline/render/view.h"

namespace semexp::render {
namespace {

constexpr int kTree = 4;  // ADE20K "tree": (4, 200, 3), green dominant

Eigen::Vector3d VoxelCentre(const map::SemanticOcTree& tree, const Eigen::Vector3d& p) {
  const octomap::point3d c = tree.keyToCoord(tree.coordToKey(p.x(), p.y(), p.z()));
  return {c.x(), c.y(), c.z()};
}

// A voxel of `tree` at `p`, occupied or free, with label `label`.
void SetVoxel(map::SemanticOcTree& tree, const Eigen::Vector3d& p, bool occupied, uint8_t label) {
  map::SemanticOcTreeNode* node = nullptr;
  for (int i = 0; i < 3; ++i) node = tree.updateNode(p.x(), p.y(), p.z(), occupied);
  node->label = label;
}

TEST(MapSoup, TwelveTrianglesPerOccupiedVoxelInClassColours) {
  const LabelSet labels = LabelSet::LoadNamed("ade20k150");
  const double res = 0.1;
  map::SemanticOcTree tree(res);
  const Eigen::Vector3d labelled(0.32, 0.11, 0.57);
  const Eigen::Vector3d plain(-0.44, 0.21, 0.05);
  SetVoxel(tree, labelled, true, kTree + 1);
  SetVoxel(tree, plain, true, 0);
  SetVoxel(tree, Eigen::Vector3d(1.05, 1.05, 1.05), false,
           0);  // free: not drawn

  const TriangleSoup soup = MapSoup(tree, labels);
  ASSERT_EQ(soup.triangles(), 24U);
  ASSERT_EQ(soup.normals.size(), soup.size());
  ASSERT_EQ(soup.colors.size(), soup.size());
  ASSERT_EQ(soup.labels.size(), soup.size());
  const Eigen::Vector3d centres[2] = {VoxelCentre(tree, labelled), VoxelCentre(tree, plain)};
  int seen[2] = {0, 0};
  for (size_t cube = 0; cube < 2; ++cube) {
    // The cube's 36 vertices lie at its centre ± res/2 in every coordinate.
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (size_t v = cube * 36; v < cube * 36 + 36; ++v) mean += soup.positions[v].cast<double>();
    mean /= 36;
    const int which = (mean - centres[0]).norm() < (mean - centres[1]).norm() ? 0 : 1;
    ++seen[which];
    EXPECT_NEAR((mean - centres[which]).norm(), 0, 1e-5);
    const Rgb want = which == 0 ? labels.at(kTree).color : kUnlabelledColor;
    for (size_t v = cube * 36; v < cube * 36 + 36; ++v) {
      const Eigen::Vector3d d = soup.positions[v].cast<double>() - centres[which];
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(std::abs(d[k]), res / 2, 1e-5) << v;
      for (int c = 0; c < 3; ++c) EXPECT_EQ(soup.colors[v][c], want[static_cast<size_t>(c)]);
      EXPECT_EQ(soup.labels[v], which == 0 ? kTree + 1 : 0);
      // Outward normals: the vertex lies on the face's side of the centre.
      EXPECT_NEAR(d.dot(soup.normals[v].cast<double>()), res / 2, 1e-5);
    }
  }
  EXPECT_EQ(seen[0], 1);
  EXPECT_EQ(seen[1], 1);
}

TEST(MapSoup, EmptyTreeGivesEmptySoup) {
  const map::SemanticOcTree tree(0.1);
  EXPECT_EQ(MapSoup(tree, LabelSet::LoadNamed("ade20k150")).size(), 0U);
}

TEST(PathSoup, OneBoxPerNonZeroSegmentSpanningIt) {
  const std::vector<Eigen::Vector3d> points = {
      {0, 0, 1}, {0, 0, 1}, {2, 0, 1}, {2, 1, 1}};  // one repeated point
  const double t = 0.02;
  const TriangleSoup soup = PathSoup(points, t, {0, 0, 0});
  ASSERT_EQ(soup.triangles(), 24U);  // 2 segments × 12
  for (size_t v = 0; v < 36; ++v) {  // first segment along x at y = 0, z = 1
    const Eigen::Vector3f& p = soup.positions[v];
    EXPECT_NEAR(std::abs(p.x() - 1.0F), 1.0F + t / 2, 1e-5);
    EXPECT_NEAR(std::abs(p.y()), t / 2, 1e-5);
    EXPECT_NEAR(std::abs(p.z() - 1.0F), t / 2, 1e-5);
  }
}

TEST(ViewpointSoup, ArrowAlongTheOpticalAxis) {
  const Transform T_W_C = CameraFromYaw(Eigen::Vector3d(1, 2, 1.5), M_PI / 2);  // looks along +y
  const TriangleSoup soup = ViewpointSoup({T_W_C}, 0.5, 0.02, {255, 0, 0});
  ASSERT_EQ(soup.triangles(), 12U + 6U);  // shaft box + pyramid tip
  double max_y = -1e9;
  double min_y = 1e9;
  for (const Eigen::Vector3f& p : soup.positions) {
    max_y = std::max(max_y, static_cast<double>(p.y()));
    min_y = std::min(min_y, static_cast<double>(p.y()));
    EXPECT_NEAR(p.x(), 1.0, 0.031);
    EXPECT_NEAR(p.z(), 1.5, 0.031);
  }
  EXPECT_NEAR(min_y, 2.0, 1e-5);
  EXPECT_NEAR(max_y, 2.5, 1e-5);  // the apex
}

TEST(FrameBox, KeepsEveryCornerInsideTheImage) {
  Bounds box;
  box.Extend(Eigen::Vector3d(-3, -1, 0));
  box.Extend(Eigen::Vector3d(4, 5, 2.5));
  for (const CameraPlacement placement : {CameraPlacement::kOblique, CameraPlacement::kTop}) {
    const char* name = placement == CameraPlacement::kTop ? "top" : "oblique";
    const FigureView view = FrameBox(placement, box, 400, 300);
    const Transform T_C_W = view.T_W_C.inverse();
    double max_x = 0;
    double max_y = 0;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d p((i & 1) != 0 ? box.max.x() : box.min.x(),
                              (i & 2) != 0 ? box.max.y() : box.min.y(),
                              (i & 4) != 0 ? box.max.z() : box.min.z());
      const Eigen::Vector3d q = T_C_W * p;
      ASSERT_GT(q.z(), view.near_clip) << name;
      ASSERT_LT(q.z(), view.far_clip) << name;
      const Eigen::Vector2d uv = view.camera.Project(q);
      EXPECT_GE(uv.x(), 0) << name;
      EXPECT_LE(uv.x(), 399) << name;
      EXPECT_GE(uv.y(), 0) << name;
      EXPECT_LE(uv.y(), 299) << name;
      max_x = std::max(max_x, std::abs(uv.x() - view.camera.cx));
      max_y = std::max(max_y, std::abs(uv.y() - view.camera.cy));
    }
    // Tight: one image dimension is nearly filled (margin 0.94).
    EXPECT_GT(std::max(max_x / 200, max_y / 150), 0.9) << name;
  }
  // Top view: image right = world +x, image down = world -y, looking straight
  // down.
  const FigureView top = FrameBox(CameraPlacement::kTop, box, 400, 300);
  EXPECT_NEAR((top.T_W_C.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 0, 1e-12);
  EXPECT_NEAR((top.T_W_C.linear().col(0) - Eigen::Vector3d(1, 0, 0)).norm(), 0, 1e-12);
}

TEST(RenderMap, OneVoxelSeenFromAboveHasItsDepthAndClassHue) {
  const LabelSet labels = LabelSet::LoadNamed("ade20k150");
  const double res = 0.2;
  map::SemanticOcTree tree(res);
  SetVoxel(tree, Eigen::Vector3d(0.1, 0.1, 0.1), true, kTree + 1);
  const Eigen::Vector3d centre = VoxelCentre(tree, Eigen::Vector3d(0.1, 0.1, 0.1));

  Bounds box;
  box.Extend(centre - Eigen::Vector3d::Constant(4 * res));
  box.Extend(centre + Eigen::Vector3d::Constant(4 * res));
  const FigureView view = FrameBox(CameraPlacement::kTop, box, 160, 120);
  Renderer renderer(160, 120);
  renderer.SetScene(MapSoup(tree, labels));
  const RenderedView out = renderer.Render(view.camera, view.T_W_C, view.near_clip, view.far_clip);
  const ImageU8 image = OnWhite(out);

  // The optical axis passes through the box centre: pixel (cx, cy) = (80, 60)
  // sees the top face.
  const double want_depth = view.T_W_C.translation().z() - (centre.z() + res / 2);
  EXPECT_NEAR(out.depth.at(80, 60), want_depth, 1e-3 * want_depth);
  EXPECT_EQ(out.labels.at(80, 60), kTree + 1);
  const Rgb color = labels.at(kTree).color;  // (4, 200, 3)
  const int g = image.at(80, 60, 1);
  EXPECT_GT(g, image.at(80, 60, 0) + 60);
  EXPECT_GT(g, image.at(80, 60, 2) + 60);
  // Shading scales the colour by a light factor in [0.3, 1].
  EXPECT_GE(g, static_cast<int>(0.3 * color[1]));
  EXPECT_LE(g, static_cast<int>(color[1]) + 1);
  // Corners of the image see nothing: white, no depth.
  for (const auto& [u, v] :
       {std::pair{0, 0}, std::pair{159, 0}, std::pair{0, 119}, std::pair{159, 119}}) {
    EXPECT_EQ(out.depth.at(u, v), 0.0F);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(image.at(u, v, c), 255);
  }
  // The cube covers about (res / pixel footprint)^2 pixels: footprint = depth /
  // fx.
  size_t hit = 0;
  for (const float d : out.depth.data) hit += d > 0 ? 1 : 0;
  const double side_px = res * view.camera.fx / want_depth;
  EXPECT_NEAR(static_cast<double>(hit), side_px * side_px, 0.15 * side_px * side_px + 4 * side_px);
}

}  // namespace
}  // namespace semexp::render
