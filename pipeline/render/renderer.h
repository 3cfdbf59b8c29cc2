#pragma once

#include <memory>

#include "pipeline/core/camera.h"
#include "pipeline/core/image.h"
#include "pipeline/core/mesh.h"
#include "pipeline/core/pose.h"

namespace semexp::render {

// What one view of a scene gives: every image has the camera's size, row 0 at the top.
struct RenderedView {
  ImageU8 rgb;         // shaded colour, 3 channels
  ImageF32 depth;      // z-depth along the optical axis in metres, 0 where nothing was hit
  ImageU16 labels;     // class id + 1 of the surface seen, 0 = none
  ImageU16 instances;  // instance id of the surface seen, 0 = none
};

// Offscreen OpenGL (OSMesa, llvmpipe) renderer of triangle soups seen through a pinhole camera.
// Pixel (u, v) samples the ray through its centre, the same convention as
// PinholeCamera::Backproject, so rendered depth agrees with analytic distance. One instance owns
// one GL context; use it from one thread.
class Renderer {
 public:
  Renderer(int width, int height);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Uploads the scene; replaces any previous one.
  void SetScene(const TriangleSoup& soup);

  // Renders the scene from T_W_C with `camera` (its size must match the renderer's). Surfaces
  // nearer than `near_clip` or farther than `far_clip` (metres along z) are not seen.
  RenderedView Render(const PinholeCamera& camera, const Transform& T_W_C, double near_clip,
                      double far_clip);

  int width() const;
  int height() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A figure's image: the rendered colour, white (255) where nothing was hit
// (depth 0).
ImageU8 OnWhite(const RenderedView& view);

}  // namespace semexp::render
