#pragma once
// Triangle meshes with per-vertex normals and colours, and the primitives the world and the targets are
// built from. Object frames follow the world's NED axes: x forward/north, y right/east, z down, so
// "up" is -z and an object standing on the ground spans z in [-height, 0].

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace skytrack::sim {

using Vec3f = Eigen::Vector3f;

struct Mesh {
  std::vector<Vec3f> positions;
  std::vector<Vec3f> normals;
  std::vector<Vec3f> colors;  // linear RGB albedo in [0, 1]
  std::vector<uint32_t> indices;
  // Every triangle is wound counter-clockwise seen from outside (right-hand rule about the outward
  // normal) and the surface is closed, so the renderer may skip the faces turned away from the camera
  // (back-face culling: they are always behind a front face). The make_* primitives are; a mesh built by
  // hand is not unless it says so.
  bool closed_outward = false;

  // Appends another mesh transformed by T (normals rotated; a mirroring T reverses the winding, so that
  // outward stays outward). The result is closed_outward when both parts are (an empty mesh takes the other's).
  void append(const Mesh& other, const Eigen::Affine3f& T = Eigen::Affine3f::Identity());
  [[nodiscard]] bool empty() const { return indices.empty(); }
};

// The primitives below are closed_outward.
// Axis-aligned box of the given size, centred at the origin.
Mesh make_box(const Vec3f& size, const Vec3f& color);
// Cylinder along z from z = 0 (base) up to z = -height, `segments` sides, closed.
Mesh make_cylinder(float radius, float height, int segments, const Vec3f& color);
// Cone with its base at z = 0 and apex at z = -height.
Mesh make_cone(float radius, float height, int segments, const Vec3f& color);
// UV sphere centred at the origin.
Mesh make_sphere(float radius, int slices, int stacks, const Vec3f& color);

}  // namespace skytrack::sim
