#include "pipeline/render/renderer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <array>
#include <string>
#include <vector>

#include "pipeline/core/error.h"

namespace semexp::render {
namespace {

constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position_W;
layout(location = 1) in vec3 normal_W;
layout(location = 2) in vec3 color;
layout(location = 3) in uint label;
layout(location = 4) in uint instance;
uniform mat4 T_C_W;
uniform mat4 projection;
out float z_C;
out vec3 shade_color;
flat out uint packed_id;
void main() {
  vec4 p_C = T_C_W * vec4(position_W, 1.0);
  z_C = p_C.z;
  // Lambert with a fixed sky light plus a weaker headlight, both two-sided: faces stay
  // distinguishable from any side.
  vec3 n = normalize(normal_W);
  vec3 sky = normalize(vec3(0.35, 0.55, 1.0));
  vec3 view = normalize(mat3(transpose(T_C_W)) * vec3(0.0, 0.0, 1.0));
  float light = 0.3 + 0.45 * abs(dot(n, sky)) + 0.25 * abs(dot(n, view));
  shade_color = clamp(color * light, 0.0, 1.0);
  packed_id = (label << 16) | (instance & 0xFFFFu);
  gl_Position = projection * p_C;
}
)";

constexpr const char* kFragmentShader = R"(#version 330 core
in float z_C;
in vec3 shade_color;
flat in uint packed_id;
layout(location = 0) out vec4 out_color;
layout(location = 1) out float out_depth;
layout(location = 2) out uint out_id;
void main() {
  out_color = vec4(shade_color, 1.0);
  out_depth = z_C;
  out_id = packed_id;
}
)";

GLuint Compile(GLenum type, const char* source) {
  const GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok == 0) {
    std::array<char, 2048> log{};
    glGetShaderInfoLog(shader, log.size(), nullptr, log.data());
    throw Error("renderer", "shader", std::string("GLSL compile failed: ") + log.data());
  }
  return shader;
}

// Column-major 4x4 for glUniformMatrix4fv.
std::array<float, 16> ToGl(const Eigen::Matrix4d& m) {
  std::array<float, 16> out{};
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) out[static_cast<size_t>(c * 4 + r)] = static_cast<float>(m(r, c));
  }
  return out;
}

}  // namespace

struct Renderer::Impl {
  int width = 0;
  int height = 0;
  OSMesaContext context = nullptr;
  std::vector<uint8_t> default_buffer;  // OSMesa needs one; we draw into our own framebuffer
  GLuint program = 0;
  GLuint fbo = 0;
  std::array<GLuint, 3> color_rbo{};
  GLuint depth_rbo = 0;
  GLuint vao = 0;
  std::array<GLuint, 5> vbo{};
  GLsizei vertex_count = 0;

  bool TryMakeCurrent() {
    return OSMesaMakeCurrent(context, default_buffer.data(), GL_UNSIGNED_BYTE, width, height) != 0;
  }
  void MakeCurrent() {
    if (!TryMakeCurrent()) throw Error("renderer", "OSMesa", "OSMesaMakeCurrent failed");
  }

  // Here rather than in ~Renderer, so that a constructor that throws halfway (a shader that does
  // not compile, an incomplete framebuffer) frees what it made too. Names still 0 are ignored.
  ~Impl() {
    if (context == nullptr) return;
    if (TryMakeCurrent()) {
      glDeleteBuffers(static_cast<GLsizei>(vbo.size()), vbo.data());
      glDeleteVertexArrays(1, &vao);
      glDeleteRenderbuffers(3, color_rbo.data());
      glDeleteRenderbuffers(1, &depth_rbo);
      glDeleteFramebuffers(1, &fbo);
      glDeleteProgram(program);
    }
    OSMesaDestroyContext(context);
  }
};

Renderer::Renderer(int width, int height) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.width = width;
  s.height = height;
  const std::array<int, 13> attribs = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24,
                                       OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                                       OSMESA_CONTEXT_MAJOR_VERSION, 3,
                                       OSMESA_CONTEXT_MINOR_VERSION, 3, 0, 0, 0};
  s.context = OSMesaCreateContextAttribs(attribs.data(), nullptr);
  if (s.context == nullptr) throw Error("renderer", "OSMesa", "cannot create a GL 3.3 core context");
  s.default_buffer.assign(static_cast<size_t>(width) * height * 4, 0);
  s.MakeCurrent();

  const GLuint vs = Compile(GL_VERTEX_SHADER, kVertexShader);
  const GLuint fs = Compile(GL_FRAGMENT_SHADER, kFragmentShader);
  s.program = glCreateProgram();
  glAttachShader(s.program, vs);
  glAttachShader(s.program, fs);
  glLinkProgram(s.program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint linked = 0;
  glGetProgramiv(s.program, GL_LINK_STATUS, &linked);
  if (linked == 0) throw Error("renderer", "shader", "GLSL link failed");

  // Colour (RGBA8), z-depth (R32F) and packed label/instance ids (R32UI) in one pass.
  glGenFramebuffers(1, &s.fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, s.fbo);
  glGenRenderbuffers(3, s.color_rbo.data());
  const std::array<GLenum, 3> formats = {GL_RGBA8, GL_R32F, GL_R32UI};
  for (size_t i = 0; i < 3; ++i) {
    glBindRenderbuffer(GL_RENDERBUFFER, s.color_rbo[i]);
    glRenderbufferStorage(GL_RENDERBUFFER, formats[i], width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + static_cast<GLenum>(i),
                              GL_RENDERBUFFER, s.color_rbo[i]);
  }
  glGenRenderbuffers(1, &s.depth_rbo);
  glBindRenderbuffer(GL_RENDERBUFFER, s.depth_rbo);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, s.depth_rbo);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    throw Error("renderer", "framebuffer", "incomplete offscreen framebuffer");
  }
  const std::array<GLenum, 3> draw = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1,
                                      GL_COLOR_ATTACHMENT2};
  glDrawBuffers(3, draw.data());

  glGenVertexArrays(1, &s.vao);
  glGenBuffers(static_cast<GLsizei>(s.vbo.size()), s.vbo.data());
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);  // the y-down projection flips winding; solids are closed anyway
  glDisable(GL_DITHER);
}

Renderer::~Renderer() = default;

int Renderer::width() const { return impl_->width; }
int Renderer::height() const { return impl_->height; }

void Renderer::SetScene(const TriangleSoup& soup) {
  Impl& s = *impl_;
  s.MakeCurrent();
  glBindVertexArray(s.vao);
  auto upload = [&](int index, const void* data, size_t bytes) {
    glBindBuffer(GL_ARRAY_BUFFER, s.vbo[static_cast<size_t>(index)]);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(bytes), data, GL_STATIC_DRAW);
    glEnableVertexAttribArray(static_cast<GLuint>(index));
  };
  const size_t n = soup.size();
  upload(0, soup.positions.data(), n * sizeof(Eigen::Vector3f));
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Eigen::Vector3f), nullptr);
  upload(1, soup.normals.data(), n * sizeof(Eigen::Vector3f));
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(Eigen::Vector3f), nullptr);
  upload(2, soup.colors.data(), n * 3);
  glVertexAttribPointer(2, 3, GL_UNSIGNED_BYTE, GL_TRUE, 3, nullptr);
  upload(3, soup.labels.data(), n * sizeof(uint16_t));
  glVertexAttribIPointer(3, 1, GL_UNSIGNED_SHORT, sizeof(uint16_t), nullptr);
  upload(4, soup.instances.data(), n * sizeof(uint16_t));
  glVertexAttribIPointer(4, 1, GL_UNSIGNED_SHORT, sizeof(uint16_t), nullptr);
  s.vertex_count = static_cast<GLsizei>(n);
}

namespace {

// The pinhole camera as a GL projection. Image row v lands in framebuffer row v (read back
// bottom-up = top-down image) and pixel (u, v) samples the ray through its centre:
// x_ndc = 2 (u + 0.5) / W − 1 with u = fx x/z + cx.
Eigen::Matrix4d Projection(const PinholeCamera& camera, double near_clip, double far_clip) {
  const double W = camera.width;
  const double H = camera.height;
  Eigen::Matrix4d projection = Eigen::Matrix4d::Zero();
  projection(0, 0) = 2.0 * camera.fx / W;
  projection(0, 2) = (2.0 * camera.cx + 1.0) / W - 1.0;
  projection(1, 1) = 2.0 * camera.fy / H;
  projection(1, 2) = (2.0 * camera.cy + 1.0) / H - 1.0;
  projection(2, 2) = (far_clip + near_clip) / (far_clip - near_clip);
  projection(2, 3) = -2.0 * far_clip * near_clip / (far_clip - near_clip);
  projection(3, 2) = 1.0;
  return projection;
}

// The three attachments read back: colour without alpha, depth, and the ids split into label
// and instance.
RenderedView ReadBack(int width, int height) {
  RenderedView out;
  ImageU8 rgba(width, height, 4);
  out.depth = ImageF32(width, height);
  Image<uint32_t> ids(width, height);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data.data());
  glReadBuffer(GL_COLOR_ATTACHMENT1);
  glReadPixels(0, 0, width, height, GL_RED, GL_FLOAT, out.depth.data.data());
  glReadBuffer(GL_COLOR_ATTACHMENT2);
  glReadPixels(0, 0, width, height, GL_RED_INTEGER, GL_UNSIGNED_INT, ids.data.data());
  if (glGetError() != GL_NO_ERROR) throw Error("renderer", "readback", "GL error");

  out.rgb = ImageU8(width, height, 3);
  out.labels = ImageU16(width, height);
  out.instances = ImageU16(width, height);
  for (size_t i = 0; i < ids.data.size(); ++i) {
    for (size_t c = 0; c < 3; ++c) out.rgb.data[i * 3 + c] = rgba.data[i * 4 + c];
    out.labels.data[i] = static_cast<uint16_t>(ids.data[i] >> 16);
    out.instances.data[i] = static_cast<uint16_t>(ids.data[i] & 0xFFFFU);
  }
  return out;
}

}  // namespace

RenderedView Renderer::Render(const PinholeCamera& camera, const Transform& T_W_C, double near_clip,
                              double far_clip) {
  Impl& s = *impl_;
  Require(camera.width == s.width && camera.height == s.height, "renderer", "camera",
          "camera size differs from the renderer's");
  Require(near_clip > 0 && far_clip > near_clip, "renderer", "clip", "expected 0 < near < far");
  s.MakeCurrent();
  glBindFramebuffer(GL_FRAMEBUFFER, s.fbo);
  glViewport(0, 0, s.width, s.height);
  const Eigen::Matrix4d projection = Projection(camera, near_clip, far_clip);
  const Eigen::Matrix4d T_C_W = T_W_C.inverse().matrix();

  const std::array<float, 4> background = {0.0F, 0.0F, 0.0F, 1.0F};
  const std::array<float, 4> no_depth = {0.0F, 0.0F, 0.0F, 0.0F};
  const std::array<GLuint, 4> no_id = {0, 0, 0, 0};
  const float far_depth = 1.0F;
  glClearBufferfv(GL_COLOR, 0, background.data());
  glClearBufferfv(GL_COLOR, 1, no_depth.data());
  glClearBufferuiv(GL_COLOR, 2, no_id.data());
  glClearBufferfv(GL_DEPTH, 0, &far_depth);

  glUseProgram(s.program);
  const auto proj = ToGl(projection);
  const auto view = ToGl(T_C_W);
  glUniformMatrix4fv(glGetUniformLocation(s.program, "projection"), 1, GL_FALSE, proj.data());
  glUniformMatrix4fv(glGetUniformLocation(s.program, "T_C_W"), 1, GL_FALSE, view.data());
  glBindVertexArray(s.vao);
  if (s.vertex_count > 0) glDrawArrays(GL_TRIANGLES, 0, s.vertex_count);
  glFinish();
  return ReadBack(s.width, s.height);
}

ImageU8 OnWhite(const RenderedView& view) {
  ImageU8 rgb = view.rgb;
  for (size_t i = 0; i < view.depth.data.size(); ++i) {
    if (view.depth.data[i] > 0) continue;
    for (size_t c = 0; c < 3; ++c) rgb.data[i * 3 + c] = 255;
  }
  return rgb;
}

}  // namespace semexp::render
