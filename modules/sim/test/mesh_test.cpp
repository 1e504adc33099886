#include "skytrack/sim/mesh.hpp"

#include <gtest/gtest.h>

#include <string>

namespace skytrack::sim {
namespace {

// Every triangle of a closed_outward mesh turns counter-clockwise about its outward side: its
// right-hand normal agrees with the vertex normals and points away from the (convex) shape's centre.
void expect_outward(const Mesh& m, const Vec3f& centre, const std::string& what) {
  ASSERT_TRUE(m.closed_outward) << what;
  int checked = 0;
  for (std::size_t k = 0; k + 2 < m.indices.size(); k += 3) {
    const Vec3f& a = m.positions[m.indices[k]];
    const Vec3f& b = m.positions[m.indices[k + 1]];
    const Vec3f& c = m.positions[m.indices[k + 2]];
    const Vec3f n = (b - a).cross(c - a);
    if (n.norm() <= 1e-4f * (b - a).norm() * (c - a).norm()) continue;  // the degenerate triangles at a sphere's poles
    const Vec3f vn = m.normals[m.indices[k]] + m.normals[m.indices[k + 1]] + m.normals[m.indices[k + 2]];
    EXPECT_GT(n.dot(vn), 0.0f) << what << ", triangle " << k / 3;
    EXPECT_GT(n.dot((a + b + c) / 3.0f - centre), 0.0f) << what << ", triangle " << k / 3;
    ++checked;
  }
  EXPECT_GT(checked, 0) << what;
}

TEST(Mesh, PrimitivesAreClosedAndWoundOutward) {
  const Vec3f col(0.5f, 0.5f, 0.5f);
  expect_outward(make_box(Vec3f(1.0f, 2.0f, 3.0f), col), Vec3f::Zero(), "box");
  expect_outward(make_cylinder(0.5f, 2.0f, 12, col), Vec3f(0, 0, -1.0f), "cylinder");
  expect_outward(make_cone(0.5f, 2.0f, 12, col), Vec3f(0, 0, -0.5f), "cone");
  expect_outward(make_sphere(1.0f, 16, 10, col), Vec3f::Zero(), "sphere");
}

TEST(Mesh, AppendKeepsOutwardWindingUnderMirrorsAndTracksClosedness) {
  const Vec3f col(0.5f, 0.5f, 0.5f);
  Mesh m;
  Eigen::Affine3f T = Eigen::Affine3f::Identity();
  T.translate(Vec3f(3, 0, 0));
  T.scale(Vec3f(-1.0f, 1.0f, 2.0f));  // a mirror, and a stretch (normals by the inverse transpose)
  m.append(make_box(Vec3f(1, 1, 1), col), T);
  expect_outward(m, Vec3f(3, 0, 0), "mirrored, stretched box");
  Mesh open;  // a single quad built by hand: not closed
  open.positions = {Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(1, 1, 0)};
  open.normals.assign(3, Vec3f(0, 0, 1));
  open.colors.assign(3, col);
  open.indices = {0, 1, 2};
  m.append(open);
  EXPECT_FALSE(m.closed_outward);
}

}  // namespace
}  // namespace skytrack::sim
