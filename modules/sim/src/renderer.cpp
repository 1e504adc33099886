#include "skytrack/sim/renderer.hpp"

#define EGL_EGLEXT_PROTOTYPES 1
#define GL_GLEXT_PROTOTYPES 1
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/glcorearb.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>

#include "ground_raster.hpp"

namespace skytrack::sim {

namespace {

const char* kObjectVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_color;
uniform mat4 u_clip_from_object;
uniform mat3 u_world_rot;
uniform vec3 u_sun_dir;
uniform float u_sun;
uniform float u_ambient;
uniform float u_unlit;
out vec3 v_color;
void main() {
  gl_Position = u_clip_from_object * vec4(a_pos, 1.0);
  vec3 n = normalize(u_world_rot * a_normal);
  float lambert = max(dot(n, u_sun_dir), 0.0);
  v_color = mix(a_color * (u_ambient + u_sun * lambert), a_color, u_unlit);
}
)";

const char* kObjectFs = R"(#version 330 core
in vec3 v_color;
uniform float u_id;
uniform float u_tag;
layout(location = 0) out vec4 o_color;
layout(location = 1) out float o_id;
void main() {
  o_color = vec4(v_color, u_tag);
  o_id = u_id;
}
)";

// Resets the depth buffer to 1.0 (what glClearBufferfv(GL_DEPTH, 1.0) stores) over a set of window
// rectangles in one draw. llvmpipe has no scissored clears: Mesa's state tracker draws each one as a
// quad, saving and restoring the pipeline state around it. One draw for all the rectangles: -3 % of
// the OpenGL part of a frame (0.975 against 1.001 ms, the two alternating frame by frame in one run,
// seed 1, 60 s; 4.75 rectangles a frame). The quads' edges sit on whole pixels (centres at .5), so
// they cover exactly the rectangles' pixels, as the scissor did; the depth is exactly 1.0, colour
// writes are masked off. The same frames.
const char* kDepthResetVs = R"(#version 330 core
layout(location = 0) in vec2 a_px;
uniform vec2 u_ndc_per_px;
void main() {
  gl_Position = vec4(a_px * u_ndc_per_px - 1.0, 0.0, 1.0);
}
)";

const char* kDepthResetFs = R"(#version 330 core
void main() {
  gl_FragDepth = 1.0;
}
)";

struct EglDisplayState {
  EGLDisplay display = EGL_NO_DISPLAY;
  std::string error;
  std::string lp_num_threads;  // LP_NUM_THREADS when the display was initialised ("" if unset)
};

// One EGL display for the process, initialised once: Mesa reads LP_NUM_THREADS then (the process sets
// it before; this library never changes the environment).
EglDisplayState& egl_display() {
  static EglDisplayState state;
  static std::once_flag once;
  std::call_once(once, [] {
    const char* lp = std::getenv(kLlvmpipeThreadsEnv);
    state.lp_num_threads = lp != nullptr ? lp : "";
    const char* client_ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    EGLDisplay d = EGL_NO_DISPLAY;
    if (client_ext != nullptr && std::strstr(client_ext, "EGL_MESA_platform_surfaceless") != nullptr) {
      auto get_platform_display =
          reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
      if (get_platform_display != nullptr)
        d = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    }
    if (d == EGL_NO_DISPLAY) d = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    EGLint major = 0, minor = 0;
    if (d == EGL_NO_DISPLAY || eglInitialize(d, &major, &minor) != EGL_TRUE) {
      state.error = "EGL: no display could be initialised (error 0x" + [] {
        char buf[16];
        std::snprintf(buf, sizeof buf, "%x", static_cast<unsigned>(eglGetError()));
        return std::string(buf);
      }() + "); install Mesa's EGL (libegl1-mesa / libegl-mesa0, libgl1-mesa-dri)";
      return;
    }
    state.display = d;
  });
  return state;
}

std::string shader_log(GLuint obj, bool program) {
  GLint len = 0;
  if (program) glGetProgramiv(obj, GL_INFO_LOG_LENGTH, &len);
  else glGetShaderiv(obj, GL_INFO_LOG_LENGTH, &len);
  std::string log(static_cast<std::size_t>(std::max(len, 1)), '\0');
  if (program) glGetProgramInfoLog(obj, len, nullptr, log.data());
  else glGetShaderInfoLog(obj, len, nullptr, log.data());
  return log;
}

Result<GLuint> compile_program(const char* vs_src, const char* fs_src, const char* name) {
  auto compile = [&](GLenum type, const char* src) -> Result<GLuint> {
    const GLuint s = glCreateShader(type);
    glShaderSource(s, 1, &src, nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) return make_error(ErrorCode::kInternal, std::string("renderer: shader '") + name + "' does not compile: " + shader_log(s, false));
    return s;
  };
  auto vs = compile(GL_VERTEX_SHADER, vs_src);
  if (!vs) return vs.error();
  auto fs = compile(GL_FRAGMENT_SHADER, fs_src);
  if (!fs) return fs.error();
  const GLuint p = glCreateProgram();
  glAttachShader(p, *vs);
  glAttachShader(p, *fs);
  glLinkProgram(p);
  glDeleteShader(*vs);
  glDeleteShader(*fs);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) return make_error(ErrorCode::kInternal, std::string("renderer: program '") + name + "' does not link: " + shader_log(p, true));
  return p;
}

// Meshes are drawn, cleared and read back only where their chunks can show: runs of at most this many
// consecutive triangles whose bounding boxes touch (one tree or building is one or a few chunks; the
// world's occluders are one mesh).
constexpr std::size_t kChunkTriangles = 64;
constexpr float kChunkGap_m = 0.05f;  // triangles this close to a chunk's box join it

struct MeshChunk {
  Eigen::AlignedBox3f box;  // object space
  GLsizei first = 0, count = 0;  // indices
};

struct GpuMesh {
  GLuint vao = 0, vbo = 0, ebo = 0;
  GLsizei count = 0;
  std::vector<MeshChunk> chunks;  // in index order, covering every triangle
  bool cull = false;              // closed and wound outward: back faces are skipped
};

// Window-pixel rectangle that holds every fragment of `box` under clip_from_object (pixel (u, v) at
// window (u + 0.5, v + 0.5)), or an empty one when the box lies outside the view volume. The box is
// clipped to the near plane z_clip >= -w_clip first, as OpenGL clips its triangles, so the projected
// vertices of what is left bound the fragments.
cv::Rect chunk_rect(const Eigen::Matrix4d& clip_from_object, const Eigen::AlignedBox3f& box, int W, int H) {
  std::array<Eigen::Vector4d, 8> c;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3f p = box.corner(static_cast<Eigen::AlignedBox3f::CornerType>(i));
    c[static_cast<std::size_t>(i)] = clip_from_object * Eigen::Vector4d(p.x(), p.y(), p.z(), 1.0);
  }
  for (int a = 0; a < 3; ++a) {
    bool above = true, below = true;
    for (const Eigen::Vector4d& q : c) {
      above = above && q(a) > q(3);
      below = below && q(a) < -q(3);
    }
    if (above || below) return {};
  }
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  bool any = false;
  auto add = [&](const Eigen::Vector4d& q) {
    if (q(3) <= 1e-9) {  // on or behind the eye (only by rounding after clipping): be conservative
      x0 = y0 = -1e300;
      x1 = y1 = 1e300;
      any = true;
      return;
    }
    const double x = (q(0) / q(3) + 1.0) * 0.5 * W, y = (q(1) / q(3) + 1.0) * 0.5 * H;
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
    any = true;
  };
  for (std::size_t i = 0; i < 8; ++i) {
    const double di = c[i](2) + c[i](3);
    if (di >= 0.0) add(c[i]);
    for (std::size_t bit = 1; bit < 8; bit <<= 1) {  // the three edges from corner i to a larger index
      const std::size_t j = i | bit;
      if (j == i) continue;
      const double dj = c[j](2) + c[j](3);
      if ((di < 0.0) != (dj < 0.0)) add(c[i] + (di / (di - dj)) * (c[j] - c[i]));
    }
  }
  if (!any) return {};
  // One pixel of margin for the float matrix OpenGL uses.
  const double lx = std::clamp(std::floor(x0) - 1.0, 0.0, static_cast<double>(W));
  const double ly = std::clamp(std::floor(y0) - 1.0, 0.0, static_cast<double>(H));
  const double hx = std::clamp(std::ceil(x1) + 1.0, 0.0, static_cast<double>(W));
  const double hy = std::clamp(std::ceil(y1) + 1.0, 0.0, static_cast<double>(H));
  return {static_cast<int>(lx), static_cast<int>(ly), static_cast<int>(hx - lx), static_cast<int>(hy - ly)};
}

// Adds r to a set of rectangles, merging it with one it overlaps or touches when their bounding
// rectangle covers little more than the two (each is cleared and read back: the bounding rectangle of
// two trees far apart would be mostly sky). Rectangles may overlap; clearing or reading a pixel twice
// is harmless.
void add_rect(std::vector<cv::Rect>& rects, cv::Rect r) {
  if (r.empty()) return;
  bool merged = true;
  while (merged) {
    merged = false;
    for (std::size_t i = 0; i < rects.size(); ++i) {
      const cv::Rect& q = rects[i];
      if (r.x > q.x + q.width || q.x > r.x + r.width || r.y > q.y + q.height || q.y > r.y + r.height) continue;
      const double both = static_cast<double>(r.area()) + q.area() - (r & q).area();
      if (static_cast<double>((r | q).area()) > 1.25 * both) continue;
      r |= q;
      rects.erase(rects.begin() + static_cast<std::ptrdiff_t>(i));
      merged = true;
      break;
    }
  }
  rects.push_back(r);
}

}  // namespace

Eigen::Matrix4d clip_from_camera(double fx, double fy, double cx, double cy, int width, int height, double near_m,
                                 double far_m) {
  const double W = width, H = height;
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = 2.0 * fx / W;
  P(0, 2) = (2.0 * cx + 1.0) / W - 1.0;
  P(1, 1) = 2.0 * fy / H;
  P(1, 2) = (2.0 * cy + 1.0) / H - 1.0;
  P(2, 2) = (far_m + near_m) / (far_m - near_m);
  P(2, 3) = -2.0 * far_m * near_m / (far_m - near_m);
  P(3, 2) = 1.0;
  return P;
}

struct Renderer::Impl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  EGLSurface surface = EGL_NO_SURFACE;
  GLuint fbo = 0, rb_color = 0, rb_id = 0, rb_depth = 0;
  GLuint sky_fbo = 0, rb_sky = 0;  // 1x1: the sky colour as OpenGL stores it
  GLuint object_prog = 0;
  GLuint reset_prog = 0, reset_vao = 0, reset_vbo = 0;  // the depth reset (kDepthResetVs)
  std::vector<float> reset_vertices;                      // per frame: two triangles per rectangle
  GLint u_clip_from_object = -1, u_world_rot = -1, u_sun_dir = -1, u_sun = -1, u_ambient = -1, u_unlit = -1, u_id = -1, u_tag = -1;
  // The frame's tag, written as the alpha of every object pixel (see render()); 0: clear everything.
  int tag = 0;
  std::vector<GpuMesh> meshes;
  detail::GroundRaster ground;  // drawn on the CPU under the objects (ground_raster.hpp says why)
  bool has_ground = false;
  std::vector<uint8_t> id_buffer;
  // Per frame: the canvas rectangles that objects can reach (cleared and read back), and per item the
  // index ranges of its chunks in view.
  std::vector<cv::Rect> rects;
  std::vector<std::pair<GLsizei, GLsizei>> ranges;  // (first index, count)
  std::vector<GLsizei> counts;                        // one item's ranges, for glMultiDrawElements
  std::vector<const void*> offsets;
  std::array<float, 4> sky_cached{-1.f, -1.f, -1.f, -1.f};
  uint32_t sky_rgba = 0;

  bool make_current() const {
    if (eglGetCurrentContext() == context) return true;
    return eglMakeCurrent(display, surface, surface, context) == EGL_TRUE;
  }
};

Renderer::Renderer(std::unique_ptr<Impl> impl, int w, int h) : impl_(std::move(impl)), width_(w), height_(h) {}

Renderer::~Renderer() {
  if (!impl_ || impl_->context == EGL_NO_CONTEXT) return;
  if (impl_->make_current()) {
    for (auto& m : impl_->meshes) {
      glDeleteVertexArrays(1, &m.vao);
      glDeleteBuffers(1, &m.vbo);
      glDeleteBuffers(1, &m.ebo);
    }
    glDeleteFramebuffers(1, &impl_->fbo);
    glDeleteFramebuffers(1, &impl_->sky_fbo);
    GLuint rbs[] = {impl_->rb_color, impl_->rb_id, impl_->rb_depth, impl_->rb_sky};
    glDeleteRenderbuffers(4, rbs);
    glDeleteProgram(impl_->object_prog);
    glDeleteProgram(impl_->reset_prog);
    glDeleteVertexArrays(1, &impl_->reset_vao);
    glDeleteBuffers(1, &impl_->reset_vbo);
  }
  eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  if (impl_->surface != EGL_NO_SURFACE) eglDestroySurface(impl_->display, impl_->surface);
  eglDestroyContext(impl_->display, impl_->context);
}

Result<std::unique_ptr<Renderer>> Renderer::create(int width_px, int height_px, const RendererParams& params) {
  if (width_px <= 0 || height_px <= 0 || width_px > 8192 || height_px > 8192)
    return make_error(ErrorCode::kInvalidArgument,
                      "renderer: image size " + std::to_string(width_px) + "x" + std::to_string(height_px) +
                          " is outside 1..8192");
  EglDisplayState& ds = egl_display();
  if (ds.display == EGL_NO_DISPLAY) return make_error(ErrorCode::kUnsupported, ds.error);
  if (ds.lp_num_threads != std::to_string(params.threads))
    return make_error(ErrorCode::kFailedPrecondition,
                      "renderer: threads " + std::to_string(params.threads) + " needs " + kLlvmpipeThreadsEnv + "=" +
                          std::to_string(params.threads) + " in the environment before the first renderer (it is " +
                          (ds.lp_num_threads.empty() ? std::string("unset") : ds.lp_num_threads) +
                          "; Mesa reads it once; the skytrack app sets 0 unless it is set, CTest sets it for the tests)");
  auto impl = std::make_unique<Impl>();
  impl->display = ds.display;
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE)
    return make_error(ErrorCode::kUnsupported, "EGL: the display has no desktop OpenGL API");
  const EGLint cfg_attr[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_RED_SIZE, 8,
                             EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint n_config = 0;
  eglChooseConfig(ds.display, cfg_attr, &config, 1, &n_config);
  const EGLint ctx_attr[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3, EGL_CONTEXT_OPENGL_PROFILE_MASK,
                             EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  impl->context = eglCreateContext(ds.display, n_config > 0 ? config : nullptr, EGL_NO_CONTEXT, ctx_attr);
  if (impl->context == EGL_NO_CONTEXT)
    return make_error(ErrorCode::kUnsupported, "EGL: no OpenGL 3.3 core context (error 0x" +
                                                   std::to_string(eglGetError()) + ")");
  const char* dpy_ext = eglQueryString(ds.display, EGL_EXTENSIONS);
  const bool surfaceless = dpy_ext != nullptr && std::strstr(dpy_ext, "EGL_KHR_surfaceless_context") != nullptr;
  if (!surfaceless && n_config > 0) {
    const EGLint pb_attr[] = {EGL_WIDTH, 1, EGL_HEIGHT, 1, EGL_NONE};
    impl->surface = eglCreatePbufferSurface(ds.display, config, pb_attr);
  }
  if (!impl->make_current()) return make_error(ErrorCode::kUnsupported, "EGL: cannot make the context current");

  auto op = compile_program(kObjectVs, kObjectFs, "object");
  if (!op) return op.error();
  Impl& I = *impl;
  I.object_prog = *op;
  I.u_clip_from_object = glGetUniformLocation(I.object_prog, "u_clip_from_object");
  I.u_world_rot = glGetUniformLocation(I.object_prog, "u_world_rot");
  I.u_sun_dir = glGetUniformLocation(I.object_prog, "u_sun_dir");
  I.u_sun = glGetUniformLocation(I.object_prog, "u_sun");
  I.u_ambient = glGetUniformLocation(I.object_prog, "u_ambient");
  I.u_unlit = glGetUniformLocation(I.object_prog, "u_unlit");
  I.u_id = glGetUniformLocation(I.object_prog, "u_id");
  I.u_tag = glGetUniformLocation(I.object_prog, "u_tag");
  auto rp = compile_program(kDepthResetVs, kDepthResetFs, "depth reset");
  if (!rp) return rp.error();
  I.reset_prog = *rp;
  glUseProgram(I.reset_prog);
  glUniform2f(glGetUniformLocation(I.reset_prog, "u_ndc_per_px"), 2.0f / static_cast<float>(width_px), 2.0f / static_cast<float>(height_px));
  glGenVertexArrays(1, &I.reset_vao);
  glBindVertexArray(I.reset_vao);
  glGenBuffers(1, &I.reset_vbo);
  glBindBuffer(GL_ARRAY_BUFFER, I.reset_vbo);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 2 * sizeof(float), nullptr);
  glBindVertexArray(0);

  glGenFramebuffers(1, &I.fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, I.fbo);
  auto make_rb = [&](GLenum fmt, GLenum attachment) {
    GLuint rb = 0;
    glGenRenderbuffers(1, &rb);
    glBindRenderbuffer(GL_RENDERBUFFER, rb);
    glRenderbufferStorage(GL_RENDERBUFFER, fmt, width_px, height_px);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, attachment, GL_RENDERBUFFER, rb);
    return rb;
  };
  I.rb_color = make_rb(GL_RGBA8, GL_COLOR_ATTACHMENT0);
  I.rb_id = make_rb(GL_R8, GL_COLOR_ATTACHMENT1);
  I.rb_depth = make_rb(GL_DEPTH_COMPONENT24, GL_DEPTH_ATTACHMENT);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    return make_error(ErrorCode::kUnsupported, "renderer: the framebuffer is incomplete");
  const GLenum bufs[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  glDrawBuffers(2, bufs);
  glGenFramebuffers(1, &I.sky_fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, I.sky_fbo);
  glGenRenderbuffers(1, &I.rb_sky);
  glBindRenderbuffer(GL_RENDERBUFFER, I.rb_sky);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, 1, 1);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, I.rb_sky);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    return make_error(ErrorCode::kUnsupported, "renderer: the sky framebuffer is incomplete");
  glBindFramebuffer(GL_FRAMEBUFFER, I.fbo);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  // Back-face culling, for meshes that allow it (Mesh::closed_outward): object-space counter-clockwise
  // is front. clip_from_camera keeps the camera's y (down) as window y, which mirrors the image, so
  // counter-clockwise in the object is clockwise in the window.
  glDisable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glFrontFace(GL_CW);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);

  std::string desc = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  desc += " / ";
  desc += reinterpret_cast<const char*>(glGetString(GL_VERSION));
  if (glGetError() != GL_NO_ERROR) return make_error(ErrorCode::kInternal, "renderer: OpenGL error during set-up");
  std::unique_ptr<Renderer> r(new Renderer(std::move(impl), width_px, height_px));
  r->description_ = desc;
  r->cull_back_faces_ = params.cull_back_faces;
  return r;
}

Result<int> Renderer::upload(const Mesh& mesh) {
  if (mesh.empty() || mesh.positions.size() != mesh.normals.size() || mesh.positions.size() != mesh.colors.size())
    return make_error(ErrorCode::kInvalidArgument, "renderer: mesh is empty or its attribute arrays differ in size");
  if (!impl_->make_current()) return make_error(ErrorCode::kInternal, "EGL: cannot make the context current");
  std::vector<float> data;
  data.reserve(mesh.positions.size() * 9);
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    for (int k = 0; k < 3; ++k) data.push_back(mesh.positions[i](k));
    for (int k = 0; k < 3; ++k) data.push_back(mesh.normals[i](k));
    for (int k = 0; k < 3; ++k) data.push_back(mesh.colors[i](k));
  }
  GpuMesh g;
  for (std::size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
    Eigen::AlignedBox3f tri;
    for (std::size_t k = i; k < i + 3; ++k) {
      if (mesh.indices[k] >= mesh.positions.size())
        return make_error(ErrorCode::kInvalidArgument, "renderer: mesh index " + std::to_string(mesh.indices[k]) + " is out of range");
      tri.extend(mesh.positions[mesh.indices[k]]);
    }
    if (!g.chunks.empty()) {
      MeshChunk& c = g.chunks.back();
      Eigen::AlignedBox3f grown = c.box;
      grown.min().array() -= kChunkGap_m;
      grown.max().array() += kChunkGap_m;
      if (c.count < static_cast<GLsizei>(3 * kChunkTriangles) && grown.intersects(tri)) {
        c.box.extend(tri);
        c.count += 3;
        continue;
      }
    }
    g.chunks.push_back({tri, static_cast<GLsizei>(i), 3});
  }
  glGenVertexArrays(1, &g.vao);
  glBindVertexArray(g.vao);
  glGenBuffers(1, &g.vbo);
  glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(float)), data.data(), GL_STATIC_DRAW);
  glGenBuffers(1, &g.ebo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ebo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.indices.size() * sizeof(uint32_t)),
               mesh.indices.data(), GL_STATIC_DRAW);
  for (GLuint a = 0; a < 3; ++a) {
    glEnableVertexAttribArray(a);
    glVertexAttribPointer(a, 3, GL_FLOAT, GL_FALSE, 9 * sizeof(float), reinterpret_cast<void*>(a * 3 * sizeof(float)));
  }
  glBindVertexArray(0);
  g.count = static_cast<GLsizei>(mesh.indices.size());
  g.cull = mesh.closed_outward && cull_back_faces_;
  impl_->meshes.push_back(g);
  return static_cast<int>(impl_->meshes.size()) - 1;
}

Status Renderer::set_ground(const GroundTexture& ground) {
  if (ground.macro_bgr.empty() || ground.macro_bgr.type() != CV_8UC3)
    return make_error(ErrorCode::kInvalidArgument, "renderer: the ground texture must be a non-empty 8-bit BGR image");
  if (ground.size_n_m <= 0 || ground.size_e_m <= 0 || ground.extent_m <= 0 || ground.detail_tile_m <= 0)
    return make_error(ErrorCode::kInvalidArgument, "renderer: ground sizes must be positive");
  if (!ground.detail_bgr.empty() && ground.detail_bgr.type() != CV_8UC3)
    return make_error(ErrorCode::kInvalidArgument, "renderer: the detail texture must be an 8-bit BGR image (or empty)");
  impl_->ground = detail::GroundRaster(ground);
  impl_->has_ground = true;
  return ok_status();
}

Status Renderer::render(const Eigen::Matrix4d& clip_from_world, const std::vector<DrawItem>& items, const Lighting& light,
                        const cv::Rect& target_roi_px, cv::Mat& rgba_out, TargetCoverage* coverage) {
  Impl& I = *impl_;
  if (!I.make_current()) return make_error(ErrorCode::kInternal, "EGL: cannot make the context current");
  glBindFramebuffer(GL_FRAMEBUFFER, I.fbo);
  glViewport(0, 0, width_, height_);
  const float light_level = static_cast<float>(std::min(1.0, light.ambient + light.sun));
  const float sky[] = {static_cast<float>(light.sky_rgb.x()) * light_level, static_cast<float>(light.sky_rgb.y()) * light_level,
                       static_cast<float>(light.sky_rgb.z()) * light_level, 0.0f};  // alpha 0: ground or sky
  const float zero[] = {0.f, 0.f, 0.f, 0.f};
  const float one = 1.0f;

  // Where the objects can show: the rectangles of their chunks in view, and the coverage region (its id
  // pixels are read). Only these are drawn and read back (and their depth cleared); the rest of the
  // canvas is sky, then ground, exactly as a full clear would leave it.
  I.rects.clear();
  I.ranges.clear();
  std::vector<std::size_t> range_end(items.size(), 0);
  for (std::size_t n = 0; n < items.size(); ++n) {
    const DrawItem& it = items[n];
    if (it.mesh >= 0 && it.mesh < static_cast<int>(I.meshes.size())) {
      const GpuMesh& g = I.meshes[static_cast<std::size_t>(it.mesh)];
      const Eigen::Matrix4d clip_from_object = clip_from_world * it.T_world_object.cast<double>();
      for (const MeshChunk& c : g.chunks) {
        const cv::Rect r = chunk_rect(clip_from_object, c.box, width_, height_);
        if (r.empty()) continue;
        add_rect(I.rects, r);
        const GLsizei first = c.first, count = c.count;
        if (I.ranges.size() > (n == 0 ? 0 : range_end[n - 1]) && I.ranges.back().first + I.ranges.back().second == first)
          I.ranges.back().second += count;  // consecutive chunks: one draw
        else
          I.ranges.emplace_back(first, count);
      }
    }
    range_end[n] = I.ranges.size();
  }
  if (coverage != nullptr) add_rect(I.rects, target_roi_px & cv::Rect(0, 0, width_, height_));

  // Clearing is most of llvmpipe's work here, so the image is not cleared: each frame's objects write
  // their own tag (1..kTags) as alpha, and after the read-back a pixel whose alpha is not this frame's
  // tag is a stale one, shown as the sky (then the ground) as a clear would have left it. Every kTags
  // frames everything is cleared, so tags never repeat among the stale pixels. The depth buffer is
  // cleared where objects can show, the id buffer in the coverage region only (the only pixels read).
  constexpr int kTags = 250;
  if (I.tag == 0 || I.tag >= kTags) {
    glClearBufferfv(GL_COLOR, 0, sky);
    glClearBufferfv(GL_COLOR, 1, zero);
    glClearBufferfv(GL_DEPTH, 0, &one);
    I.tag = 1;
  } else {
    ++I.tag;
    I.reset_vertices.clear();
    for (const cv::Rect& r : I.rects) {
      const auto x0 = static_cast<float>(r.x), y0 = static_cast<float>(r.y);
      const auto x1 = static_cast<float>(r.x + r.width), y1 = static_cast<float>(r.y + r.height);
      I.reset_vertices.insert(I.reset_vertices.end(), {x0, y0, x1, y0, x1, y1, x0, y0, x1, y1, x0, y1});
    }
    if (!I.reset_vertices.empty()) {
      glUseProgram(I.reset_prog);
      glBindVertexArray(I.reset_vao);
      glBindBuffer(GL_ARRAY_BUFFER, I.reset_vbo);
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(I.reset_vertices.size() * sizeof(float)), I.reset_vertices.data(),
                   GL_STREAM_DRAW);
      glDisable(GL_CULL_FACE);
      glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
      glDepthFunc(GL_ALWAYS);
      glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(I.reset_vertices.size() / 2));
      glDepthFunc(GL_LESS);
      glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
      glBindVertexArray(0);
    }
    glEnable(GL_SCISSOR_TEST);
    const cv::Rect roi = target_roi_px & cv::Rect(0, 0, width_, height_);
    if (coverage != nullptr && roi.area() > 0) {
      glScissor(roi.x, roi.y, roi.width, roi.height);
      glClearBufferfv(GL_COLOR, 1, zero);
    }
    glDisable(GL_SCISSOR_TEST);
  }

  const Eigen::Vector3f sun_dir = light.sun_dir_world.normalized().cast<float>();
  glUseProgram(I.object_prog);
  glUniform1f(I.u_tag, static_cast<float>(I.tag) / 255.0f);
  glUniform3fv(I.u_sun_dir, 1, sun_dir.data());
  glUniform1f(I.u_sun, static_cast<float>(light.sun));
  glUniform1f(I.u_ambient, static_cast<float>(light.ambient));

  auto draw_items = [&](DrawRole role) {
    for (std::size_t n = 0; n < items.size(); ++n) {
      const DrawItem& it = items[n];
      const std::size_t r0 = n == 0 ? 0 : range_end[n - 1], r1 = range_end[n];
      if (it.role != role || r0 == r1) continue;
      const Eigen::Matrix4f clip_from_object = (clip_from_world * it.T_world_object.cast<double>()).cast<float>();
      const Eigen::Matrix3f R = it.T_world_object.topLeftCorner<3, 3>();
      glUniformMatrix4fv(I.u_clip_from_object, 1, GL_FALSE, clip_from_object.data());  // column-major, as Eigen
      glUniformMatrix3fv(I.u_world_rot, 1, GL_FALSE, R.data());
      glUniform1f(I.u_unlit, it.unlit ? 1.0f : 0.0f);
      const GpuMesh& g = I.meshes[static_cast<std::size_t>(it.mesh)];
      // A closed mesh's faces turned away are always behind its front faces: skipping them changes no
      // pixel (but for ties on silhouette edges) and saves llvmpipe their set-up and binning, much of
      // its cost on small triangles (-20 % of the render time in the default scenario). A camera
      // inside a closed mesh sees nothing of it.
      if (g.cull) glEnable(GL_CULL_FACE);
      else glDisable(GL_CULL_FACE);
      glBindVertexArray(g.vao);
      // The item's ranges in one call (the same triangles in the same order as one draw per range).
      I.counts.clear();
      I.offsets.clear();
      for (std::size_t k = r0; k < r1; ++k) {
        I.counts.push_back(I.ranges[k].second);
        I.offsets.push_back(reinterpret_cast<const void*>(static_cast<std::uintptr_t>(I.ranges[k].first) * sizeof(uint32_t)));
      }
      glMultiDrawElements(GL_TRIANGLES, I.counts.data(), GL_UNSIGNED_INT, I.offsets.data(), static_cast<GLsizei>(I.counts.size()));
    }
  };
  // The id buffer (cleared to 0): targets first, writing 1; then everything else writes 0.5 through a
  // MIN blend. So 1 marks the target's visible pixels, 0.5 those that an object in front hides, 0 the rest.
  // (One 8-bit channel instead of two, visible and present, written through per-channel masks: -0.17 ms
  // a frame in llvmpipe, the same coverage.)
  glUniform1f(I.u_id, 1.0f);
  draw_items(DrawRole::kTarget);
  glEnablei(GL_BLEND, 1);
  glBlendEquationi(1, GL_MIN);
  glUniform1f(I.u_id, 0.5f);
  draw_items(DrawRole::kScene);
  glDisablei(GL_BLEND, 1);

  glBindVertexArray(0);
  glDisable(GL_CULL_FACE);

  // The sky as OpenGL stores the clear colour (1x1 clear and read-back, when the colour changes).
  if (!std::equal(sky, sky + 4, I.sky_cached.begin())) {
    glBindFramebuffer(GL_FRAMEBUFFER, I.sky_fbo);
    glViewport(0, 0, 1, 1);
    glClearBufferfv(GL_COLOR, 0, sky);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glReadPixels(0, 0, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, &I.sky_rgba);
    std::copy(sky, sky + 4, I.sky_cached.begin());
    glBindFramebuffer(GL_FRAMEBUFFER, I.fbo);
    glViewport(0, 0, width_, height_);
  }
  rgba_out.create(height_, width_, CV_8UC4);
  SKYTRACK_CHECK(rgba_out.isContinuous(), "renderer: a new read-back image is not continuous");
  auto* px = reinterpret_cast<uint32_t*>(rgba_out.data);
  std::fill(px, px + static_cast<std::size_t>(width_) * height_, I.sky_rgba);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glPixelStorei(GL_PACK_ROW_LENGTH, width_);
  const uint32_t tag_bits = static_cast<uint32_t>(I.tag) << 24;
  for (const cv::Rect& r : I.rects) {
    glReadPixels(r.x, r.y, r.width, r.height, GL_RGBA, GL_UNSIGNED_BYTE, rgba_out.ptr(r.y, r.x));
    // This frame's objects (alpha = tag) get alpha 255; stale pixels become the sky. (Rectangles may
    // overlap: each read-back brings its pixels back as OpenGL has them, so none is seen twice here.)
    // (Sky and width in locals: read through references they could alias the row's unsigned ints,
    // which kept this loop scalar.)
    const uint32_t sky_px = I.sky_rgba;
    const int rw = r.width;
    for (int y = r.y; y < r.y + r.height; ++y) {
      uint32_t* row = px + static_cast<std::size_t>(y) * width_ + r.x;
      for (int x = 0; x < rw; ++x) row[x] = (row[x] & 0xFF000000u) == tag_bits ? (row[x] | 0xFF000000u) : sky_px;
    }
  }
  glPixelStorei(GL_PACK_ROW_LENGTH, 0);
  if (I.has_ground) {
    const double up_dot_sun = std::max(0.0, -light.sun_dir_world.normalized().z());
    I.ground.draw(clip_from_world, static_cast<float>(light.ambient + light.sun * up_dot_sun), rgba_out);
  }

  if (coverage != nullptr) {
    *coverage = TargetCoverage{};
    const cv::Rect roi = target_roi_px & cv::Rect(0, 0, width_, height_);
    if (roi.area() > 0) {
      I.id_buffer.resize(static_cast<std::size_t>(roi.area()));
      glReadBuffer(GL_COLOR_ATTACHMENT1);
      glReadPixels(roi.x, roi.y, roi.width, roi.height, GL_RED, GL_UNSIGNED_BYTE, I.id_buffer.data());
      int x0 = roi.width, y0 = roi.height, x1 = -1, y1 = -1;
      for (int y = 0; y < roi.height; ++y) {
        const uint8_t* row = I.id_buffer.data() + static_cast<std::size_t>(y) * roi.width;
        for (int x = 0; x < roi.width; ++x) {
          if (row[x] > 63) ++coverage->unoccluded_px;  // 0.5 or 1: the target is there
          if (row[x] > 191) {                          // 1: and nothing in front
            ++coverage->visible_px;
            x0 = std::min(x0, x);
            x1 = std::max(x1, x);
            y0 = std::min(y0, y);
            y1 = std::max(y1, y);
          }
        }
      }
      if (x1 >= 0) coverage->visible_box_px = cv::Rect(roi.x + x0, roi.y + y0, x1 - x0 + 1, y1 - y0 + 1);
    }
  }
  const GLenum err = glGetError();
  if (err != GL_NO_ERROR) return make_error(ErrorCode::kInternal, "renderer: OpenGL error 0x" + std::to_string(err) + " while rendering");
  return ok_status();
}

}  // namespace skytrack::sim
