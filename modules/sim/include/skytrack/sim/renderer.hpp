#pragma once
// Headless OpenGL renderer on EGL (Mesa's surfaceless platform; llvmpipe on machines without a GPU).
//
// One OpenGL 3.3 core context per Renderer, used from the thread that calls render(). llvmpipe's own
// rasteriser threads come from LP_NUM_THREADS, which Mesa reads when the EGL display is first initialised
// in the process. A library does not change the process environment: the process sets it before the
// first Renderer (apps/skytrack/main.cpp sets 0 unless it is set; CTest sets 0 for every test), and
// Renderer::create fails (kFailedPrecondition) when it differs from RendererParams::threads, so the
// thread count asked for is the one used. The default 0 makes llvmpipe rasterise on the calling thread
// itself: one render thread in all, on one core, so frame times are comparable and CPU time of the
// simulation thread is the whole cost (1 would add one worker thread that the caller waits for).
//
// Pixels: the projection maps pixel u's centre to window x = u + 0.5 and v to window y = v + 0.5, so the
// framebuffer's first row read back is the image's top row (no flip) and a point lands exactly where
// PinholeCamera::project puts it. Two colour attachments: the image (RGBA8) and a coverage buffer (R8):
// targets are drawn first writing 1, then the rest of the scene writes 0.5 through a MIN blend, so 1 is
// a visible target pixel, 0.5 a target pixel that an occluder in front hides, 0 no target.
//
// Ground: OpenGL draws only the objects (alpha 1) over the sky (alpha 0); the textured ground plane is
// then filled in on the CPU wherever alpha is 0 and the ray meets it (src/ground_raster.hpp: the same
// projection, mip-mapped bilinear sampling and light as the former OpenGL ground, at under half the
// cost on llvmpipe). Objects never dip below z = 0, so they always hide the ground behind them.

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "skytrack/core/geometry.hpp"
#include "skytrack/core/result.hpp"
#include "skytrack/sim/mesh.hpp"

namespace skytrack::sim {

// The environment variable Mesa's llvmpipe reads for its rasteriser threads (see above).
inline constexpr const char* kLlvmpipeThreadsEnv = "LP_NUM_THREADS";

struct RendererParams {
  int threads = 0;  // llvmpipe worker threads (must equal LP_NUM_THREADS); 0: rasterise on the calling thread (issue 3: one render thread)
  bool cull_back_faces = true;  // skip the back faces of closed meshes (Mesh::closed_outward): the same pixels, faster
  template <class V>
  void visit(V& v) {
    v.field("threads", threads, 0, 64);
    v.field("cull_back_faces", cull_back_faces);
  }
};

// Ground plane z = 0 with a macro texture (row 0 = north edge, column 0 = west edge) modulated by a tiled
// detail texture (mid-grey 128 = unchanged). Textures whose sides are not powers of two are resized up
// to the next ones (bicubic) when set.
struct GroundTexture {
  cv::Mat macro_bgr;           // CV_8UC3
  double north_max_m = 100.0;  // world north of the texture's top edge
  double east_min_m = -100.0;  // world east of its left edge
  double size_n_m = 200.0;     // metres covered by its height
  double size_e_m = 200.0;     // metres covered by its width
  bool mirror = false;         // outside the texture: mirror (an image) or repeat (a tileable texture)
  cv::Mat detail_bgr;          // CV_8UC3, tileable; empty = none (modulates by detail / 128)
  double detail_tile_m = 2.0;  // metres per detail tile
  double extent_m = 500.0;     // the ground quad spans +-extent around the origin
};

struct Lighting {
  Vec3 sun_dir_world = Vec3(-0.45, -0.45, -0.77).normalized();  // unit vector towards the sun (NED)
  double sun = 0.65;       // direct light scale
  double ambient = 0.45;   // ambient light scale
  Vec3 sky_rgb = Vec3(0.62, 0.74, 0.90);
};

enum class DrawRole { kScene, kTarget };

struct DrawItem {
  int mesh = -1;
  Eigen::Matrix4f T_world_object = Eigen::Matrix4f::Identity();
  DrawRole role = DrawRole::kScene;
  bool unlit = false;  // emits its colour unshaded (markers)
};

struct TargetCoverage {
  int visible_px = 0;       // target pixels that nothing hides
  int unoccluded_px = 0;    // target pixels were no occluder in front
  cv::Rect visible_box_px;  // tight box of the visible pixels, empty when none
};

// OpenGL clip coordinates of a point in the camera optical frame for an ideal pinhole camera
// (fx, fy, cx, cy in pixels) rendered into a width x height canvas; depth range [near, far].
Eigen::Matrix4d clip_from_camera(double fx, double fy, double cx, double cy, int width, int height, double near_m,
                                 double far_m);

class Renderer {
 public:
  static Result<std::unique_ptr<Renderer>> create(int width_px, int height_px, const RendererParams& params = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Uploads a mesh and returns its id for DrawItem::mesh.
  Result<int> upload(const Mesh& mesh);
  Status set_ground(const GroundTexture& ground);
  // Renders the ground and the items. The image is RGBA (CV_8UC4), top row first, alpha 0 on the sky;
  // `coverage` (optional)
  // counts target pixels inside target_roi_px (clipped to the image).
  Status render(const Eigen::Matrix4d& clip_from_world, const std::vector<DrawItem>& items, const Lighting& light,
                const cv::Rect& target_roi_px, cv::Mat& rgba_out, TargetCoverage* coverage);

  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }
  // GL_RENDERER and GL_VERSION, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) / 4.5 (Core Profile) Mesa 22.3.6".
  [[nodiscard]] const std::string& description() const { return description_; }

 private:
  struct Impl;
  explicit Renderer(std::unique_ptr<Impl> impl, int w, int h);
  std::unique_ptr<Impl> impl_;
  int width_;
  int height_;
  std::string description_;
  bool cull_back_faces_ = true;
};

}  // namespace skytrack::sim
