#pragma once
// The ground plane z = 0, textured, drawn on the CPU under what OpenGL drew (private to the renderer).
//
// Why not OpenGL: the ground covers most of every frame, and llvmpipe spends about 2 ms of a 640x360
// frame on one core shading it (0.6 ms for the quad alone, 1.5 ms for one bilinear mip-mapped fetch per
// pixel). A plane needs no rasteriser: pixel -> ground point is a homography, inverted once per frame
// from the same clip_from_world matrix OpenGL uses, so the ground lands on exactly the pixels the camera
// model predicts. The sampling is what OpenGL did: GL_LINEAR_MIPMAP_NEAREST on a 2x2 box-filtered mip
// chain (glGenerateMipmap), with the level chosen per pixel from the exact derivatives of the
// homography (OpenGL 4.5 core spec, section 8.14.1, eq. 8.7 with rho = max of the two derivative
// lengths), repeat or mirrored-repeat wrap (section 8.14.2), then times the light; the optional detail
// texture is sampled nearest-texel of the nearest level and modulates by detail / 128 (mid-grey = 1).
// Depth range and extent: a pixel shows ground only where OpenGL would have drawn the ground quad, i.e.
// the ray meets z = 0 in front of the camera, between the near and far planes, inside +-extent.

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "skytrack/core/simd.hpp"
#include "skytrack/sim/renderer.hpp"

namespace skytrack::sim::detail {

class GroundRaster {
 public:
  GroundRaster() = default;
  // `ground` has been validated by Renderer::set_ground.
  explicit GroundRaster(const GroundTexture& ground);

  // Writes the lit ground into every pixel of `rgba` (CV_8UC4, RGBA, row 0 = top) whose alpha is 0 and
  // whose ray meets the ground quad; other pixels are left as they are. clip_from_world is the matrix
  // given to OpenGL (pixel (u, v) is at window (u + 0.5, v + 0.5)).
  // simd::active() picks the code of both passes: the coordinates for x86-64-v4, v3 or portable (v3 and
  // v4 contract multiply-adds into FMA, so a few texel positions differ by a rounding), the shading with
  // AVX2, SSE2 or portable C++ (the same bytes from the same coordinates). Tests compare every level the
  // host runs with the portable one, each pass alone through the overload below.
  void draw(const Eigen::Matrix4d& clip_from_world, float light, cv::Mat& rgba) const;
  // The same with the level of each pass given (both must be available: simd::available_isas()).
  void draw(const Eigen::Matrix4d& clip_from_world, float light, cv::Mat& rgba, simd::Isa coordinate_isa, simd::Isa shade_isa) const;

 private:
  // Mip chain of a power-of-two texture in one image: level 0 at the left, levels 1.. stacked to its
  // right, each padded by one texel of its wrap, so a level's origin follows from its number.
  struct Atlas {
    std::vector<uint32_t> texels;  // RGBA
    // The bilinear atlas (with_pairs): texel i and the one below it, i + stride, side by side at 2 i,
    // so that one 16-byte load at 2 i holds a pixel's whole 2x2 footprint, t(x, y), t(x, y + 1),
    // t(x + 1, y), t(x + 1, y + 1). `texels` is then left empty.
    std::vector<uint32_t> pairs;
    int stride = 0;                // texels per atlas row
    int w0 = 0, h0 = 0;            // level 0 size (powers of two)
    int levels = 0;                // down to the level whose smaller side is 1
    bool mirror = false;
    [[nodiscard]] bool empty() const { return levels == 0; }
    [[nodiscard]] std::size_t origin(int level) const {  // index of texel (0, 0) of a level
      const int x = level == 0 ? 1 : w0 + 3;
      const int y = level == 0 ? 1 : h0 - 2 * (h0 >> level) + 2 * (level - 1) + 1;
      return static_cast<std::size_t>(y) * stride + x;
    }
  };
  static Atlas build(const cv::Mat& bgr, bool mirror, bool with_pairs);

  Atlas macro_, detail_;
  double north_max_m_ = 0, east_min_m_ = 0;
  double texel_per_m_e_ = 1, texel_per_m_n_ = 1;  // macro level 0 (after resizing to powers of two)
  double detail_texel_per_m_ = 1;
  double extent_m_ = 0;
  float offset_x_ = 0, offset_y_ = 0;  // whole level-0 periods added so that texel coordinates are positive
  float detail_offset_ = 0;
  mutable std::vector<int32_t> idx_, fxy_, didx_;  // per-row scratch
};

}  // namespace skytrack::sim::detail
