#pragma once
// The static world: a textured ground plane (z = 0), occluders (boxes, cylinders, trees) that can hide the
// target completely, and the lighting over time. Occluders are also solid for ray queries (ultrasonic
// range, geometric visibility) with the same primitives the renderer draws (a tree's crown is a sphere,
// drawn as a 16x10 polygon sphere).

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "skytrack/core/geometry.hpp"
#include "skytrack/core/result.hpp"
#include "skytrack/core/time.hpp"
#include "skytrack/sim/mesh.hpp"
#include "skytrack/sim/renderer.hpp"

namespace skytrack::sim {

struct GroundParams {
  std::string texture = "procedural";  // procedural (grass; also "grass") | water | snow | asphalt | image (an
                                       // aerial image, north up); the procedural ones use procedural_size_*
  std::string image_path;              // used when texture = image
  double image_width_m = 200.0;        // metres covered by the image width (the height follows its aspect)
  double image_center_n_m = 0.0;       // world position of the image centre
  double image_center_e_m = 0.0;
  int procedural_size_px = 2048;       // procedural texture resolution (tiled)
  double procedural_size_m = 51.2;     // metres covered by one tile: 2.5 cm texels, about a pixel's footprint
                                       // from 5 m (wider than any view from that height, so the tiling is unseen)
  int detail_size_px = 256;            // optional fine detail texture, tiled (for coarse aerial images)
  double detail_tile_m = 2.0;          // metres per detail tile
  double detail_strength = 0.0;        // 0 = none (modulates the ground by detail / 128; about +0.3 ms a frame)
  double extent_m = 500.0;             // the ground spans +-extent metres around the origin
  template <class V>
  void visit(V& v) {
    v.field("texture", texture);
    v.field("image_path", image_path);
    v.field("image_width_m", image_width_m, 1.0, 1e5);
    v.field("image_center_n_m", image_center_n_m, -1e5, 1e5);
    v.field("image_center_e_m", image_center_e_m, -1e5, 1e5);
    v.field("procedural_size_px", procedural_size_px, 64, 8192);
    v.field("procedural_size_m", procedural_size_m, 1.0, 1e4);
    v.field("detail_size_px", detail_size_px, 16, 2048);
    v.field("detail_tile_m", detail_tile_m, 0.05, 100.0);
    v.field("detail_strength", detail_strength, 0.0, 1.0);
    v.field("extent_m", extent_m, 10.0, 1e5);
  }
};

struct OccluderParams {
  std::string shape = "box";  // box | cylinder | tree (trunk and spherical crown)
  double n_m = 0.0;           // footprint centre
  double e_m = 0.0;
  double base_m = 0.0;        // bottom above the ground (a roof or canopy can float)
  double height_m = 4.0;      // vertical extent (tree: total height)
  double length_m = 4.0;      // box: along its yaw direction
  double width_m = 4.0;       // box: across
  double radius_m = 1.5;      // cylinder radius; tree crown radius
  double yaw_deg = 0.0;       // box orientation: length along this heading
  std::vector<double> color_rgb{0.62, 0.58, 0.55};  // albedo
  bool walkable = false;      // targets may walk through it (a covered passage), otherwise they avoid it
  template <class V>
  void visit(V& v) {
    v.field("shape", shape);
    v.field("n_m", n_m, -1e5, 1e5);
    v.field("e_m", e_m, -1e5, 1e5);
    v.field("base_m", base_m, 0.0, 1e3);
    v.field("height_m", height_m, 0.01, 1e3);
    v.field("length_m", length_m, 0.01, 1e4);
    v.field("width_m", width_m, 0.01, 1e4);
    v.field("radius_m", radius_m, 0.01, 1e3);
    v.field("yaw_deg", yaw_deg, -360.0, 360.0);
    v.field("color_rgb", color_rgb, 0.0, 1.0);
    v.field("walkable", walkable);
  }
};

struct RandomTreesParams {
  int count = 24;                 // trees scattered at random ("world" stream)
  double area_half_m = 60.0;      // within +-area around the origin
  double height_min_m = 3.0;
  double height_max_m = 6.0;
  double crown_radius_min_m = 1.0;
  double crown_radius_max_m = 2.0;
  double clearance_m = 4.0;       // kept away from the start points, passes and other occluders
  template <class V>
  void visit(V& v) {
    v.field("count", count, 0, 10000);
    v.field("area_half_m", area_half_m, 1.0, 1e4);
    v.field("height_min_m", height_min_m, 0.5, 100.0);
    v.field("height_max_m", height_max_m, 0.5, 100.0);
    v.field("crown_radius_min_m", crown_radius_min_m, 0.1, 50.0);
    v.field("crown_radius_max_m", crown_radius_max_m, 0.1, 50.0);
    v.field("clearance_m", clearance_m, 0.0, 100.0);
  }
};

// Light level changes (a cloud passing): scales of the sun and the ambient light, linear in between.
struct LightingKeyframe {
  double t_s = 0.0;
  double sun_scale = 1.0;
  double ambient_scale = 1.0;
  template <class V>
  void visit(V& v) {
    v.field("t_s", t_s, 0.0, 1e7);
    v.field("sun_scale", sun_scale, 0.0, 10.0);
    v.field("ambient_scale", ambient_scale, 0.0, 10.0);
  }
};

struct LightingParams {
  double sun_azimuth_deg = 135.0;   // direction of the sun, clockwise from north
  double sun_elevation_deg = 50.0;  // above the horizon
  double sun = 0.65;                // direct light
  double ambient = 0.45;            // sky light
  std::vector<double> sky_rgb{0.62, 0.74, 0.90};
  std::vector<LightingKeyframe> keyframes;  // YAML list "keyframes"; empty = constant light
  template <class V>
  void visit(V& v) {
    v.field("sun_azimuth_deg", sun_azimuth_deg, -360.0, 360.0);
    v.field("sun_elevation_deg", sun_elevation_deg, -90.0, 90.0);
    v.field("sun", sun, 0.0, 10.0);
    v.field("ambient", ambient, 0.0, 10.0);
    v.field("sky_rgb", sky_rgb, 0.0, 1.0);
  }
};

struct WorldParams {
  GroundParams ground;
  RandomTreesParams random_trees;
  LightingParams lighting;
  std::vector<OccluderParams> occluders;  // YAML list "occluders"
  template <class V>
  void visit(V& v) {
    v.section("ground", ground);
    v.section("random_trees", random_trees);
    v.section("lighting", lighting);
  }
};

// A solid primitive of an occluder.
struct Solid {
  enum class Kind { kBox, kCylinder, kSphere } kind = Kind::kBox;
  Vec3 center = Vec3::Zero();      // box/sphere centre; cylinder base centre (bottom, z = -base)
  Vec3 half_size = Vec3::Zero();   // box half extents in its own frame
  double yaw_rad = 0.0;            // box yaw
  double radius = 0.0;             // cylinder, sphere
  double height = 0.0;             // cylinder
};

// Footprint a walking target must avoid (inflated when tested). A walkable one (a covered passage) is
// entered only by a forced pass (target.random_waypoints.passes), never by a random leg.
struct Footprint {
  Vec2 center = Vec2::Zero();
  Vec2 half_size = Vec2::Zero();  // box half extents (0 for a circle)
  double yaw_rad = 0.0;
  double radius = 0.0;            // circle radius (0 for a box)
  bool walkable = false;
};

class World {
 public:
  // `keep_clear` are points (north, east) that random trees stay away from.
  static Result<World> create(const WorldParams& params, uint64_t seed, const std::vector<Vec2>& keep_clear);

  [[nodiscard]] const std::vector<Solid>& solids() const { return solids_; }
  [[nodiscard]] const std::vector<Footprint>& obstacles() const { return obstacles_; }
  [[nodiscard]] const std::vector<OccluderParams>& occluders() const { return occluders_; }
  // All occluders as one mesh (one draw call).
  [[nodiscard]] const Mesh& occluder_mesh() const { return mesh_; }
  // Distance along a unit ray to the first occluder, up to max_m.
  [[nodiscard]] std::optional<double> ray_hit(const Vec3& origin, const Vec3& dir, double max_m) const;
  // Distance to the first solid or the ground plane.
  [[nodiscard]] std::optional<double> ray_hit_with_ground(const Vec3& origin, const Vec3& dir, double max_m) const;
  [[nodiscard]] Lighting lighting_at(Timestamp t) const;
  // The ground texture, made from the "world" stream or loaded from the image file.
  [[nodiscard]] Result<GroundTexture> make_ground_texture(uint64_t seed) const;
  [[nodiscard]] const WorldParams& params() const { return params_; }

 private:
  WorldParams params_;
  std::vector<OccluderParams> occluders_;  // given and random trees
  std::vector<Solid> solids_;
  std::vector<Footprint> obstacles_;
  Mesh mesh_;
};

// Procedural, tileable ground texture: grass with soil patches, gravel paths and scattered detail.
cv::Mat make_procedural_ground(int size_px, double size_m, uint64_t seed);
// The other procedural, tileable ground textures (each from its own "world" stream, deterministic per seed):
// open water (depth tone, wind ripples, glints, floating debris), snow (drifts, melted patches, tracks,
// twigs), asphalt (wear, sealed cracks, dashed lane markings every 12.8 m, oil stains).
cv::Mat make_water_ground(int size_px, double size_m, uint64_t seed);
cv::Mat make_snow_ground(int size_px, double size_m, uint64_t seed);
cv::Mat make_asphalt_ground(int size_px, double size_m, uint64_t seed);
// The names world.ground.texture accepts for a procedural texture, and the texture of a name (nullopt for
// an unknown name or "image").
const std::vector<std::string>& procedural_ground_textures();
std::optional<cv::Mat> make_named_ground(const std::string& texture, int size_px, double size_m, uint64_t seed);
// Fine tileable detail texture centred on mid-grey.
cv::Mat make_detail_texture(int size_px, double strength, uint64_t seed);

}  // namespace skytrack::sim
