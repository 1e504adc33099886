#include "skytrack/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "skytrack/core/random.hpp"

namespace skytrack::sim {

namespace {

Vec3f color_of(const std::vector<double>& rgb, const Vec3f& fallback) {
  return rgb.size() == 3 ? Vec3f(static_cast<float>(rgb[0]), static_cast<float>(rgb[1]), static_cast<float>(rgb[2]))
                         : fallback;
}

Eigen::Affine3f placement(double n, double e, double z, double yaw) {
  Eigen::Affine3f T = Eigen::Affine3f::Identity();
  T.translate(Eigen::Vector3f(static_cast<float>(n), static_cast<float>(e), static_cast<float>(z)));
  T.rotate(Eigen::AngleAxisf(static_cast<float>(yaw), Eigen::Vector3f::UnitZ()));
  return T;
}

// Slab test; returns the entry distance (or 0 when inside).
std::optional<double> ray_box(const Vec3& o, const Vec3& d, const Solid& s) {
  const Eigen::AngleAxisd Rinv(-s.yaw_rad, Vec3::UnitZ());
  const Vec3 ol = Rinv * (o - s.center), dl = Rinv * d;
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (std::abs(dl(i)) < 1e-12) {
      if (std::abs(ol(i)) > s.half_size(i)) return std::nullopt;
      continue;
    }
    double a = (-s.half_size(i) - ol(i)) / dl(i), b = (s.half_size(i) - ol(i)) / dl(i);
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return std::nullopt;
  }
  return t0;
}

std::optional<double> ray_sphere(const Vec3& o, const Vec3& d, const Solid& s) {
  const Vec3 oc = o - s.center;
  const double b = oc.dot(d), c = oc.squaredNorm() - s.radius * s.radius;
  const double disc = b * b - c;
  if (disc < 0.0) return std::nullopt;
  const double sq = std::sqrt(disc);
  const double t0 = -b - sq, t1 = -b + sq;
  if (t1 < 0.0) return std::nullopt;
  return std::max(t0, 0.0);
}

// Vertical cylinder from z = center.z (bottom) up to z = center.z - height.
std::optional<double> ray_cylinder(const Vec3& o, const Vec3& d, const Solid& s) {
  const double z_bot = s.center.z(), z_top = s.center.z() - s.height;
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  // Vertical slab.
  if (std::abs(d.z()) < 1e-12) {
    if (o.z() > z_bot || o.z() < z_top) return std::nullopt;
  } else {
    double a = (z_top - o.z()) / d.z(), b = (z_bot - o.z()) / d.z();
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  // Infinite cylinder.
  const Vec2 oc = o.head<2>() - s.center.head<2>(), dh = d.head<2>();
  const double A = dh.squaredNorm(), B = oc.dot(dh), C = oc.squaredNorm() - s.radius * s.radius;
  if (A < 1e-12) {
    if (C > 0.0) return std::nullopt;
  } else {
    const double disc = B * B - A * C;
    if (disc < 0.0) return std::nullopt;
    const double sq = std::sqrt(disc);
    t0 = std::max(t0, (-B - sq) / A);
    t1 = std::min(t1, (-B + sq) / A);
  }
  if (t0 > t1) return std::nullopt;
  return t0;
}

// Tileable value noise with `cells` lattice cells across, cubic interpolation.
cv::Mat value_noise(int size, int cells, Rng& rng) {
  cv::Mat lattice(cells, cells, CV_32F);
  for (int y = 0; y < cells; ++y)
    for (int x = 0; x < cells; ++x) lattice.at<float>(y, x) = static_cast<float>(rng.uniform());
  cv::Mat padded;
  cv::copyMakeBorder(lattice, padded, 2, 2, 2, 2, cv::BORDER_WRAP);
  const double s = static_cast<double>(size) / cells;
  cv::Mat up;
  cv::resize(padded, up, cv::Size(), s, s, cv::INTER_CUBIC);
  const int off = static_cast<int>(std::lround(2 * s));
  return up(cv::Rect(off, off, size, size)).clone();
}

cv::Mat fbm(int size, int base_cells, int octaves, Rng& rng) {
  cv::Mat acc = cv::Mat::zeros(size, size, CV_32F);
  double amp = 1.0, total = 0.0;
  int cells = base_cells;
  for (int o = 0; o < octaves && cells <= size; ++o) {
    acc += value_noise(size, cells, rng) * amp;
    total += amp;
    amp *= 0.5;
    cells *= 2;
  }
  return acc / total;
}

}  // namespace

cv::Mat make_procedural_ground(int size_px, double size_m, uint64_t seed) {
  Rng rng(seed, "world_ground");
  // Feature sizes in metres, whatever the resolution.
  auto cells = [&](double feature_m) { return std::max(2, static_cast<int>(std::lround(size_m / feature_m))); };
  const cv::Mat tone = fbm(size_px, cells(12.0), 6, rng);   // grass tone, 12 m and finer
  const cv::Mat soil = fbm(size_px, cells(16.0), 5, rng);   // soil patches
  const cv::Mat grain = fbm(size_px, cells(0.8), 3, rng);   // tufts, 0.8 m and finer
  const cv::Mat blades = fbm(size_px, std::min(size_px, cells(0.1)), 1, rng);  // grass blades, 10 cm
  cv::Mat img(size_px, size_px, CV_32FC3);
  const cv::Vec3f grass_a(0.13f, 0.42f, 0.27f), grass_b(0.22f, 0.58f, 0.45f), dirt(0.30f, 0.44f, 0.56f);  // BGR
  for (int y = 0; y < size_px; ++y) {
    for (int x = 0; x < size_px; ++x) {
      const float t = std::clamp((tone.at<float>(y, x) - 0.3f) * 2.5f, 0.0f, 1.0f);
      cv::Vec3f c = grass_a * (1.0f - t) + grass_b * t;
      const float s = std::clamp((soil.at<float>(y, x) - 0.58f) * 8.0f, 0.0f, 1.0f);
      c = c * (1.0f - s) + dirt * s;
      const float texel = static_cast<float>(rng.uniform(-0.18, 0.18));  // per-texel speckle (blades, pebbles)
      img.at<cv::Vec3f>(y, x) = c * (0.45f + 0.45f * grain.at<float>(y, x) + 0.6f * blades.at<float>(y, x) + texel);
    }
  }
  // Gravel paths: random polylines, drawn with wrap-around so the tile stays seamless.
  const double px_per_m = size_px / size_m;
  const int n_paths = std::max(1, static_cast<int>(std::lround(rng.uniform(0.5, 1.5) * size_m * size_m / 1500.0)));
  for (int k = 0; k < n_paths; ++k) {
    std::vector<cv::Point> pts;
    cv::Point2d p(rng.uniform(0, size_px), rng.uniform(0, size_px));
    double heading = rng.uniform(0, 2 * kPi);
    for (int i = 0; i < 14; ++i) {
      pts.emplace_back(static_cast<int>(p.x), static_cast<int>(p.y));
      heading += rng.normal(0.0, 0.35);
      const double step = std::min(12.0, size_m / 10.0) * px_per_m;
      p += cv::Point2d(std::cos(heading) * step, std::sin(heading) * step);
    }
    const int width = std::max(1, static_cast<int>(rng.uniform(1.2, 2.4) * px_per_m));
    const cv::Scalar gravel(0.47, 0.56, 0.62);
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        std::vector<cv::Point> shifted;
        for (const auto& q : pts) shifted.emplace_back(q.x + dx * size_px, q.y + dy * size_px);
        cv::polylines(img, shifted, false, gravel, width, cv::LINE_AA);
      }
  }
  // Scattered stones and flowers.
  const int dots = static_cast<int>(size_m * size_m / 2.0);  // one per 2 m^2, 2.5-6 cm across
  for (int i = 0; i < dots; ++i) {
    const cv::Point c(rng.uniform_int(0, size_px - 1), rng.uniform_int(0, size_px - 1));
    const double r = rng.uniform();
    const cv::Scalar col = r < 0.5 ? cv::Scalar(0.55, 0.58, 0.60) : r < 0.75 ? cv::Scalar(0.20, 0.75, 0.85) : cv::Scalar(0.80, 0.80, 0.85);
    cv::circle(img, c, std::max(1, static_cast<int>(std::lround(rng.uniform(0.0125, 0.03) * px_per_m))), col, -1, cv::LINE_AA);
  }
  cv::Mat out;
  img.convertTo(out, CV_8UC3, 255.0);
  return out;
}

namespace {

// Draws a polyline on a tileable image with wrap-around (the 3x3 neighbouring copies), so the tile stays seamless.
void wrapped_polyline(cv::Mat& img, const std::vector<cv::Point>& pts, const cv::Scalar& color, int width) {
  const int size_px = img.cols;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      std::vector<cv::Point> shifted;
      for (const auto& q : pts) shifted.emplace_back(q.x + dx * size_px, q.y + dy * size_px);
      cv::polylines(img, shifted, false, color, width, cv::LINE_AA);
    }
}

// A wandering polyline of `n` points from a random start (pixel coordinates, may leave the tile).
std::vector<cv::Point> random_walk(int size_px, int n, double step_px, double turn_sigma_rad, Rng& rng) {
  std::vector<cv::Point> pts;
  cv::Point2d p(rng.uniform(0, size_px), rng.uniform(0, size_px));
  double heading = rng.uniform(0, 2 * kPi);
  for (int i = 0; i < n; ++i) {
    pts.emplace_back(static_cast<int>(p.x), static_cast<int>(p.y));
    heading += rng.normal(0.0, turn_sigma_rad);
    p += cv::Point2d(std::cos(heading) * step_px, std::sin(heading) * step_px);
  }
  return pts;
}

// Tileable value noise with cells_x by cells_y lattice cells (anisotropic when they differ), cubic
// interpolation; the same construction as value_noise (which the grass texture keeps, byte for byte).
cv::Mat value_noise_xy(int size, int cells_x, int cells_y, Rng& rng) {
  cv::Mat lattice(cells_y, cells_x, CV_32F);
  for (int y = 0; y < cells_y; ++y)
    for (int x = 0; x < cells_x; ++x) lattice.at<float>(y, x) = static_cast<float>(rng.uniform());
  cv::Mat padded;
  cv::copyMakeBorder(lattice, padded, 2, 2, 2, 2, cv::BORDER_WRAP);
  const double sx = static_cast<double>(size) / cells_x, sy = static_cast<double>(size) / cells_y;
  cv::Mat up;
  cv::resize(padded, up, cv::Size(static_cast<int>(std::lround((cells_x + 4) * sx)), static_cast<int>(std::lround((cells_y + 4) * sy))),
             0, 0, cv::INTER_CUBIC);
  const int ox = static_cast<int>(std::lround(2 * sx)), oy = static_cast<int>(std::lround(2 * sy));
  return up(cv::Rect(ox, oy, size, size)).clone();
}

// A filled disc, drawn with wrap-around.
void wrapped_disc(cv::Mat& img, const cv::Point& c, int radius, const cv::Scalar& color) {
  const int size_px = img.cols;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const cv::Point q(c.x + dx * size_px, c.y + dy * size_px);
      if (q.x + radius < 0 || q.y + radius < 0 || q.x - radius >= size_px || q.y - radius >= size_px) continue;
      cv::circle(img, q, radius, color, -1, cv::LINE_AA);
    }
}

cv::Mat to_8u(const cv::Mat& img) {
  cv::Mat out;
  img.convertTo(out, CV_8UC3, 255.0);
  return out;
}

}  // namespace

cv::Mat make_water_ground(int size_px, double size_m, uint64_t seed) {
  Rng rng(seed, "world_ground_water");
  auto cells = [&](double feature_m) { return std::max(2, static_cast<int>(std::lround(size_m / feature_m))); };
  const cv::Mat depth = fbm(size_px, cells(20.0), 4, rng);  // deep / shallow tone, 20 m and finer
  const cv::Mat swell = fbm(size_px, cells(3.0), 3, rng);   // wave groups
  // Ripples: crests across the wind (lattice cells 4x finer across than along: 25 cm by 1 m), and a
  // finer isotropic chop.
  const int across = std::min(size_px, cells(0.25)), along = std::max(2, across / 4);
  const cv::Mat crests = value_noise_xy(size_px, across, along, rng);
  const cv::Mat chop = value_noise_xy(size_px, std::min(size_px, cells(0.6)), std::min(size_px, cells(0.6)), rng);
  const cv::Mat ripples = 0.65 * crests + 0.35 * chop;
  const cv::Mat sparkle = value_noise_xy(size_px, std::min(size_px, cells(0.08)), std::min(size_px, cells(0.2)), rng);
  cv::Mat img(size_px, size_px, CV_32FC3);
  const cv::Vec3f deep(0.32f, 0.22f, 0.08f), shallow(0.46f, 0.40f, 0.20f);  // BGR: dark blue-green to teal
  for (int y = 0; y < size_px; ++y) {
    for (int x = 0; x < size_px; ++x) {
      const float t = std::clamp((depth.at<float>(y, x) - 0.3f) * 2.0f, 0.0f, 1.0f);
      cv::Vec3f c = deep * (1.0f - t) + shallow * t;
      const float r = ripples.at<float>(y, x), w = swell.at<float>(y, x);
      const float k = 0.70f + 0.35f * w + 0.45f * (r - 0.5f) + static_cast<float>(rng.uniform(-0.04, 0.04));
      c *= k;
      // Glints: the highest crests of the fine chop, in the wave groups, reflect the sky (a few cm wide).
      const float g = sparkle.at<float>(y, x);
      const float glint = std::clamp((g - 0.78f) * 5.0f, 0.0f, 1.0f) * std::clamp((w - 0.45f) * 4.0f, 0.0f, 1.0f);
      c = c * (1.0f - 0.7f * glint) + cv::Vec3f(0.85f, 0.84f, 0.80f) * (0.7f * glint);
      img.at<cv::Vec3f>(y, x) = c;
    }
  }
  // A few floating leaves / debris, 3-8 cm.
  const double px_per_m = size_px / size_m;
  const int dots = static_cast<int>(size_m * size_m / 40.0);
  for (int i = 0; i < dots; ++i) {
    const cv::Point c(rng.uniform_int(0, size_px - 1), rng.uniform_int(0, size_px - 1));
    wrapped_disc(img, c, std::max(1, static_cast<int>(std::lround(rng.uniform(0.015, 0.04) * px_per_m))),
                 cv::Scalar(0.18, 0.35, 0.40));
  }
  return to_8u(img);
}

cv::Mat make_snow_ground(int size_px, double size_m, uint64_t seed) {
  Rng rng(seed, "world_ground_snow");
  auto cells = [&](double feature_m) { return std::max(2, static_cast<int>(std::lround(size_m / feature_m))); };
  const cv::Mat drift = fbm(size_px, cells(10.0), 5, rng);   // drifts and hollows
  const cv::Mat patches = fbm(size_px, cells(14.0), 4, rng); // melted patches (grass and soil show through)
  const cv::Mat grain = fbm(size_px, std::min(size_px, cells(0.3)), 2, rng);  // crust, 30 cm and finer
  cv::Mat img(size_px, size_px, CV_32FC3);
  const cv::Vec3f snow_lit(0.94f, 0.93f, 0.92f), snow_shade(0.86f, 0.78f, 0.72f), ground(0.22f, 0.30f, 0.30f);  // BGR
  for (int y = 0; y < size_px; ++y) {
    for (int x = 0; x < size_px; ++x) {
      const float t = std::clamp((drift.at<float>(y, x) - 0.25f) * 2.0f, 0.0f, 1.0f);
      cv::Vec3f c = snow_shade * (1.0f - t) + snow_lit * t;
      const float s = std::clamp((patches.at<float>(y, x) - 0.66f) * 10.0f, 0.0f, 1.0f);
      c = c * (1.0f - s) + ground * s;
      const float texel = static_cast<float>(rng.uniform(-0.03, 0.03));
      img.at<cv::Vec3f>(y, x) = c * (0.90f + 0.14f * grain.at<float>(y, x) + texel);
    }
  }
  // Footprint and ski tracks: faint bluish-grey lines with wrap-around.
  const double px_per_m = size_px / size_m;
  const int n_tracks = std::max(1, static_cast<int>(std::lround(rng.uniform(0.5, 1.5) * size_m * size_m / 800.0)));
  for (int k = 0; k < n_tracks; ++k) {
    const auto pts = random_walk(size_px, 12, std::min(10.0, size_m / 8.0) * px_per_m, 0.3, rng);
    const int width = std::max(1, static_cast<int>(rng.uniform(0.15, 0.3) * px_per_m));
    wrapped_polyline(img, pts, cv::Scalar(0.86, 0.80, 0.76), width);
  }
  // Scattered twigs and stones.
  const int dots = static_cast<int>(size_m * size_m / 6.0);
  for (int i = 0; i < dots; ++i) {
    const cv::Point c(rng.uniform_int(0, size_px - 1), rng.uniform_int(0, size_px - 1));
    wrapped_disc(img, c, std::max(1, static_cast<int>(std::lround(rng.uniform(0.0125, 0.03) * px_per_m))),
                 cv::Scalar(0.25, 0.28, 0.32));
  }
  return to_8u(img);
}

cv::Mat make_asphalt_ground(int size_px, double size_m, uint64_t seed) {
  Rng rng(seed, "world_ground_asphalt");
  auto cells = [&](double feature_m) { return std::max(2, static_cast<int>(std::lround(size_m / feature_m))); };
  const cv::Mat wear = fbm(size_px, cells(12.0), 5, rng);   // worn and patched areas
  const cv::Mat grain = fbm(size_px, std::min(size_px, cells(0.2)), 2, rng);
  cv::Mat img(size_px, size_px, CV_32FC3);
  for (int y = 0; y < size_px; ++y) {
    for (int x = 0; x < size_px; ++x) {
      const float w = wear.at<float>(y, x);
      const float g = 0.20f + 0.16f * w + 0.06f * grain.at<float>(y, x) + static_cast<float>(rng.uniform(-0.05, 0.05));
      img.at<cv::Vec3f>(y, x) = cv::Vec3f(g * 1.02f, g, g * 0.98f);
    }
  }
  // Tar-sealed cracks: dark wandering lines.
  const double px_per_m = size_px / size_m;
  const int n_cracks = std::max(1, static_cast<int>(std::lround(size_m * size_m / 300.0)));
  for (int k = 0; k < n_cracks; ++k) {
    const auto pts = random_walk(size_px, 8, 0.8 * px_per_m, 0.6, rng);
    wrapped_polyline(img, pts, cv::Scalar(0.09, 0.09, 0.09), std::max(1, static_cast<int>(0.05 * px_per_m)));
  }
  // Road markings: a dashed white line every `lane_m` across the tile, north-south and east-west, at whole
  // divisions of the tile so that it stays seamless (3 m dashes, 3 m gaps, 12 cm wide).
  const int lanes = std::max(1, static_cast<int>(std::lround(size_m / 12.8)));
  const double lane_px = static_cast<double>(size_px) / lanes;
  const int width = std::max(1, static_cast<int>(std::lround(0.12 * px_per_m)));
  const double dash_px = 3.0 * px_per_m;
  const int dashes = std::max(1, static_cast<int>(std::lround(size_px / (2.0 * dash_px))));
  const double period_px = static_cast<double>(size_px) / dashes;
  const cv::Scalar paint(0.80, 0.82, 0.84), yellow(0.15, 0.70, 0.85);
  for (int l = 0; l < lanes; ++l) {
    const int pos = static_cast<int>(std::lround((l + 0.5) * lane_px));
    for (int d = 0; d < dashes; ++d) {
      const int a = static_cast<int>(std::lround(d * period_px)), b = static_cast<int>(std::lround(d * period_px + 0.5 * period_px));
      cv::line(img, {pos, a}, {pos, b}, paint, width, cv::LINE_AA);
      cv::line(img, {a, pos}, {b, pos}, l % 2 == 0 ? yellow : paint, width, cv::LINE_AA);
    }
  }
  // Oil stains.
  const int stains = static_cast<int>(size_m * size_m / 60.0);
  for (int i = 0; i < stains; ++i) {
    const cv::Point c(rng.uniform_int(0, size_px - 1), rng.uniform_int(0, size_px - 1));
    const int r = std::max(1, static_cast<int>(std::lround(rng.uniform(0.1, 0.4) * px_per_m)));
    wrapped_disc(img, c, r, cv::Scalar(0.13, 0.13, 0.13));
  }
  return to_8u(img);
}

const std::vector<std::string>& procedural_ground_textures() {
  static const std::vector<std::string> names = {"procedural", "grass", "water", "snow", "asphalt"};
  return names;
}

std::optional<cv::Mat> make_named_ground(const std::string& texture, int size_px, double size_m, uint64_t seed) {
  if (texture == "procedural" || texture == "grass") return make_procedural_ground(size_px, size_m, seed);
  if (texture == "water") return make_water_ground(size_px, size_m, seed);
  if (texture == "snow") return make_snow_ground(size_px, size_m, seed);
  if (texture == "asphalt") return make_asphalt_ground(size_px, size_m, seed);
  return std::nullopt;
}

cv::Mat make_detail_texture(int size_px, double strength, uint64_t seed) {
  Rng rng(seed, "world_detail");
  const cv::Mat n = fbm(size_px, std::max(2, size_px / 16), 3, rng);
  cv::Mat g;
  n.convertTo(g, CV_8U, 160.0 * strength, 128.0 - 80.0 * strength);
  cv::Mat out;
  cv::cvtColor(g, out, cv::COLOR_GRAY2BGR);
  return out;
}

Result<World> World::create(const WorldParams& params, uint64_t seed, const std::vector<Vec2>& keep_clear) {
  World w;
  w.params_ = params;
  for (std::size_t i = 0; i < params.occluders.size(); ++i) {
    const auto& o = params.occluders[i];
    if (o.shape != "box" && o.shape != "cylinder" && o.shape != "tree")
      return make_error(ErrorCode::kInvalidArgument, "world: occluders[" + std::to_string(i) + "].shape '" + o.shape +
                                                         "' is not one of: box, cylinder, tree");
    if (o.color_rgb.size() != 3)
      return make_error(ErrorCode::kInvalidArgument, "world: occluders[" + std::to_string(i) + "].color_rgb needs 3 values");
  }
  w.occluders_ = params.occluders;
  const RandomTreesParams& rt = params.random_trees;
  if (rt.height_min_m > rt.height_max_m || rt.crown_radius_min_m > rt.crown_radius_max_m)
    return make_error(ErrorCode::kInvalidArgument, "world: random_trees minimum above maximum");
  Rng rng(seed, "world_trees");
  for (int k = 0; k < rt.count; ++k) {
    for (int attempt = 0; attempt < 100; ++attempt) {
      OccluderParams t;
      t.shape = "tree";
      t.n_m = rng.uniform(-rt.area_half_m, rt.area_half_m);
      t.e_m = rng.uniform(-rt.area_half_m, rt.area_half_m);
      t.height_m = rng.uniform(rt.height_min_m, rt.height_max_m);
      t.radius_m = std::min(rng.uniform(rt.crown_radius_min_m, rt.crown_radius_max_m), 0.45 * t.height_m);
      const double g = rng.uniform(0.8, 1.15);
      t.color_rgb = {0.16 * g, 0.36 * g, 0.12 * g};
      const Vec2 p(t.n_m, t.e_m);
      bool ok = true;
      for (const Vec2& c : keep_clear) ok = ok && (p - c).norm() > rt.clearance_m + t.radius_m;
      for (const auto& o : w.occluders_) {
        const double extent = o.shape == "box" ? 0.5 * std::hypot(o.length_m, o.width_m) : o.radius_m;
        ok = ok && (p - Vec2(o.n_m, o.e_m)).norm() > extent + t.radius_m + rt.clearance_m;
      }
      if (ok) {
        w.occluders_.push_back(t);
        break;
      }
    }
  }
  for (const auto& o : w.occluders_) {
    const Vec3f col = color_of(o.color_rgb, Vec3f(0.6f, 0.6f, 0.6f));
    const double yaw = deg_to_rad(o.yaw_deg);
    if (o.shape == "box") {
      Solid s;
      s.kind = Solid::Kind::kBox;
      s.center = Vec3(o.n_m, o.e_m, -(o.base_m + 0.5 * o.height_m));
      s.half_size = 0.5 * Vec3(o.length_m, o.width_m, o.height_m);
      s.yaw_rad = yaw;
      w.solids_.push_back(s);
      w.mesh_.append(make_box(s.half_size.cast<float>() * 2.0f, col), placement(s.center.x(), s.center.y(), s.center.z(), yaw));
      if (o.base_m < 2.0) w.obstacles_.push_back({Vec2(o.n_m, o.e_m), s.half_size.head<2>(), yaw, 0.0, o.walkable});
    } else if (o.shape == "cylinder") {
      Solid s;
      s.kind = Solid::Kind::kCylinder;
      s.center = Vec3(o.n_m, o.e_m, -o.base_m);
      s.radius = o.radius_m;
      s.height = o.height_m;
      w.solids_.push_back(s);
      w.mesh_.append(make_cylinder(static_cast<float>(o.radius_m), static_cast<float>(o.height_m), 16, col),
                     placement(o.n_m, o.e_m, -o.base_m, 0.0));
      if (o.base_m < 2.0) w.obstacles_.push_back({Vec2(o.n_m, o.e_m), Vec2::Zero(), 0.0, o.radius_m, o.walkable});
    } else {  // tree: trunk up to the crown centre, spherical crown at the top
      const double crown_r = std::min(o.radius_m, 0.45 * o.height_m);
      const double trunk_r = 0.08 + 0.02 * o.height_m;
      const double crown_z = -(o.base_m + o.height_m - crown_r);
      Solid trunk;
      trunk.kind = Solid::Kind::kCylinder;
      trunk.center = Vec3(o.n_m, o.e_m, -o.base_m);
      trunk.radius = trunk_r;
      trunk.height = o.height_m - crown_r;
      Solid crown;
      crown.kind = Solid::Kind::kSphere;
      crown.center = Vec3(o.n_m, o.e_m, crown_z);
      crown.radius = crown_r;
      w.solids_.push_back(trunk);
      w.solids_.push_back(crown);
      w.mesh_.append(make_cylinder(static_cast<float>(trunk_r), static_cast<float>(trunk.height), 8, Vec3f(0.30f, 0.22f, 0.14f)),
                     placement(o.n_m, o.e_m, -o.base_m, 0.0));
      w.mesh_.append(make_sphere(static_cast<float>(crown_r), 16, 10, col), placement(o.n_m, o.e_m, crown_z, 0.0));
      w.obstacles_.push_back({Vec2(o.n_m, o.e_m), Vec2::Zero(), 0.0, trunk_r, o.walkable});
    }
  }
  return w;
}

std::optional<double> World::ray_hit(const Vec3& origin, const Vec3& dir, double max_m) const {
  std::optional<double> best;
  for (const Solid& s : solids_) {
    std::optional<double> t;
    switch (s.kind) {
      case Solid::Kind::kBox: t = ray_box(origin, dir, s); break;
      case Solid::Kind::kCylinder: t = ray_cylinder(origin, dir, s); break;
      case Solid::Kind::kSphere: t = ray_sphere(origin, dir, s); break;
    }
    if (t && *t <= max_m && (!best || *t < *best)) best = t;
  }
  return best;
}

std::optional<double> World::ray_hit_with_ground(const Vec3& origin, const Vec3& dir, double max_m) const {
  std::optional<double> best = ray_hit(origin, dir, max_m);
  if (dir.z() > 1e-12 && origin.z() < 0.0) {
    const double t = -origin.z() / dir.z();
    if (t <= max_m && (!best || t < *best)) best = t;
  }
  return best;
}

Lighting World::lighting_at(Timestamp t) const {
  const LightingParams& lp = params_.lighting;
  Lighting l;
  const double az = deg_to_rad(lp.sun_azimuth_deg), el = deg_to_rad(lp.sun_elevation_deg);
  l.sun_dir_world = Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), -std::sin(el));
  if (lp.sky_rgb.size() == 3) l.sky_rgb = Vec3(lp.sky_rgb[0], lp.sky_rgb[1], lp.sky_rgb[2]);
  double sun_scale = 1.0, ambient_scale = 1.0;
  const auto& k = lp.keyframes;
  const double ts = t.seconds();
  if (!k.empty()) {
    if (ts <= k.front().t_s) {
      sun_scale = k.front().sun_scale;
      ambient_scale = k.front().ambient_scale;
    } else if (ts >= k.back().t_s) {
      sun_scale = k.back().sun_scale;
      ambient_scale = k.back().ambient_scale;
    } else {
      for (std::size_t i = 0; i + 1 < k.size(); ++i) {
        if (ts >= k[i].t_s && ts <= k[i + 1].t_s) {
          const double a = k[i + 1].t_s > k[i].t_s ? (ts - k[i].t_s) / (k[i + 1].t_s - k[i].t_s) : 1.0;
          sun_scale = k[i].sun_scale + a * (k[i + 1].sun_scale - k[i].sun_scale);
          ambient_scale = k[i].ambient_scale + a * (k[i + 1].ambient_scale - k[i].ambient_scale);
          break;
        }
      }
    }
  }
  l.sun = lp.sun * sun_scale;
  l.ambient = lp.ambient * ambient_scale;
  return l;
}

Result<GroundTexture> World::make_ground_texture(uint64_t seed) const {
  const GroundParams& g = params_.ground;
  GroundTexture t;
  t.extent_m = g.extent_m;
  t.detail_tile_m = g.detail_tile_m;
  if (g.detail_strength > 0.0) t.detail_bgr = make_detail_texture(g.detail_size_px, g.detail_strength, seed);
  if (auto macro = make_named_ground(g.texture, g.procedural_size_px, g.procedural_size_m, seed)) {
    t.macro_bgr = std::move(*macro);
    t.size_n_m = t.size_e_m = g.procedural_size_m;
    t.north_max_m = 0.5 * g.procedural_size_m;
    t.east_min_m = -0.5 * g.procedural_size_m;
    t.mirror = false;
  } else if (g.texture == "image") {
    if (g.image_path.empty()) return make_error(ErrorCode::kInvalidArgument, "world.ground.image_path: empty, but texture is 'image'");
    t.macro_bgr = cv::imread(g.image_path, cv::IMREAD_COLOR);
    if (t.macro_bgr.empty())
      return make_error(ErrorCode::kNotFound, "world.ground.image_path: cannot read an image from '" + g.image_path + "'");
    t.size_e_m = g.image_width_m;
    t.size_n_m = g.image_width_m * t.macro_bgr.rows / t.macro_bgr.cols;
    t.north_max_m = g.image_center_n_m + 0.5 * t.size_n_m;
    t.east_min_m = g.image_center_e_m - 0.5 * t.size_e_m;
    t.mirror = true;
  } else {
    return make_error(ErrorCode::kInvalidArgument, "world.ground.texture: '" + g.texture + "' is not one of: procedural (grass), grass, water, snow, asphalt, image");
  }
  return t;
}

}  // namespace skytrack::sim
