#include "skytrack/sim/mesh.hpp"

#include <cmath>

namespace skytrack::sim {

namespace {

constexpr float kPiF = 3.14159265358979f;

void add_vertex(Mesh& m, const Vec3f& p, const Vec3f& n, const Vec3f& c) {
  m.positions.push_back(p);
  m.normals.push_back(n);
  m.colors.push_back(c);
}

// Quad a-b-c-d with a flat normal.
void add_quad(Mesh& m, const Vec3f& a, const Vec3f& b, const Vec3f& c, const Vec3f& d, const Vec3f& n, const Vec3f& col) {
  const auto base = static_cast<uint32_t>(m.positions.size());
  add_vertex(m, a, n, col);
  add_vertex(m, b, n, col);
  add_vertex(m, c, n, col);
  add_vertex(m, d, n, col);
  m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
}

}  // namespace

void Mesh::append(const Mesh& other, const Eigen::Affine3f& T) {
  closed_outward = empty() ? other.closed_outward : closed_outward && other.closed_outward;
  const auto base = static_cast<uint32_t>(positions.size());
  const Eigen::Matrix3f R = T.linear();
  // Normals transform by the inverse transpose (R itself for a rotation).
  const Eigen::Matrix3f N = R.isUnitary(1e-5f) ? R : Eigen::Matrix3f(R.inverse().transpose());
  for (std::size_t i = 0; i < other.positions.size(); ++i) {
    positions.push_back(T * other.positions[i]);
    normals.push_back((N * other.normals[i]).normalized());
    colors.push_back(other.colors[i]);
  }
  const bool mirrored = R.determinant() < 0.0f;
  for (std::size_t k = 0; k + 2 < other.indices.size(); k += 3) {
    indices.push_back(base + other.indices[k]);
    indices.push_back(base + other.indices[mirrored ? k + 2 : k + 1]);
    indices.push_back(base + other.indices[mirrored ? k + 1 : k + 2]);
  }
}

Mesh make_box(const Vec3f& size, const Vec3f& color) {
  Mesh m;
  const Vec3f h = size / 2.0f;
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {-1, 1}) {
      Vec3f n = Vec3f::Zero();
      n(axis) = static_cast<float>(sign);
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      Vec3f c = Vec3f::Zero();
      c(axis) = sign * h(axis);
      Vec3f du = Vec3f::Zero(), dv = Vec3f::Zero();
      du(u) = h(u);
      dv(v) = h(v);
      // du x dv points along +axis: the -axis face goes the other way round.
      if (sign > 0) add_quad(m, c - du - dv, c + du - dv, c + du + dv, c - du + dv, n, color);
      else add_quad(m, c - du - dv, c - du + dv, c + du + dv, c + du - dv, n, color);
    }
  }
  m.closed_outward = true;
  return m;
}

Mesh make_cylinder(float radius, float height, int segments, const Vec3f& color) {
  Mesh m;
  for (int i = 0; i < segments; ++i) {
    const float a0 = 2.0f * kPiF * static_cast<float>(i) / static_cast<float>(segments);
    const float a1 = 2.0f * kPiF * static_cast<float>(i + 1) / static_cast<float>(segments);
    const Vec3f p0(radius * std::cos(a0), radius * std::sin(a0), 0.0f), p1(radius * std::cos(a1), radius * std::sin(a1), 0.0f);
    const Vec3f up(0, 0, -height);
    const auto base = static_cast<uint32_t>(m.positions.size());
    const Vec3f n0(std::cos(a0), std::sin(a0), 0.0f), n1(std::cos(a1), std::sin(a1), 0.0f);
    add_vertex(m, p0, n0, color);
    add_vertex(m, p1, n1, color);
    add_vertex(m, p1 + up, n1, color);
    add_vertex(m, p0 + up, n0, color);
    // (p0 -> p0 + up -> p1 + up): counter-clockwise about the outward normal.
    m.indices.insert(m.indices.end(), {base, base + 3, base + 2, base, base + 2, base + 1});
    // Caps.
    const auto cb = static_cast<uint32_t>(m.positions.size());
    add_vertex(m, Vec3f::Zero(), Vec3f(0, 0, 1), color);
    add_vertex(m, p0, Vec3f(0, 0, 1), color);
    add_vertex(m, p1, Vec3f(0, 0, 1), color);
    add_vertex(m, up, Vec3f(0, 0, -1), color);
    add_vertex(m, p1 + up, Vec3f(0, 0, -1), color);
    add_vertex(m, p0 + up, Vec3f(0, 0, -1), color);
    m.indices.insert(m.indices.end(), {cb, cb + 1, cb + 2, cb + 3, cb + 4, cb + 5});
  }
  m.closed_outward = true;
  return m;
}

Mesh make_cone(float radius, float height, int segments, const Vec3f& color) {
  Mesh m;
  const float slope = radius / height;
  for (int i = 0; i < segments; ++i) {
    const float a0 = 2.0f * kPiF * static_cast<float>(i) / static_cast<float>(segments);
    const float a1 = 2.0f * kPiF * static_cast<float>(i + 1) / static_cast<float>(segments);
    const Vec3f p0(radius * std::cos(a0), radius * std::sin(a0), 0.0f), p1(radius * std::cos(a1), radius * std::sin(a1), 0.0f);
    const Vec3f apex(0, 0, -height);
    const Vec3f n0 = Vec3f(std::cos(a0), std::sin(a0), -slope).normalized();
    const Vec3f n1 = Vec3f(std::cos(a1), std::sin(a1), -slope).normalized();
    const Vec3f na = Vec3f(std::cos(0.5f * (a0 + a1)), std::sin(0.5f * (a0 + a1)), -slope).normalized();
    const auto base = static_cast<uint32_t>(m.positions.size());
    add_vertex(m, p0, n0, color);
    add_vertex(m, p1, n1, color);
    add_vertex(m, apex, na, color);
    add_vertex(m, Vec3f::Zero(), Vec3f(0, 0, 1), color);
    add_vertex(m, p1, Vec3f(0, 0, 1), color);
    add_vertex(m, p0, Vec3f(0, 0, 1), color);
    m.indices.insert(m.indices.end(), {base, base + 2, base + 1, base + 3, base + 5, base + 4});
  }
  m.closed_outward = true;
  return m;
}

Mesh make_sphere(float radius, int slices, int stacks, const Vec3f& color) {
  Mesh m;
  for (int j = 0; j <= stacks; ++j) {
    const float phi = kPiF * static_cast<float>(j) / static_cast<float>(stacks);
    for (int i = 0; i <= slices; ++i) {
      const float th = 2.0f * kPiF * static_cast<float>(i) / static_cast<float>(slices);
      const Vec3f n(std::sin(phi) * std::cos(th), std::sin(phi) * std::sin(th), std::cos(phi));
      add_vertex(m, radius * n, n, color);
    }
  }
  const auto row = static_cast<uint32_t>(slices + 1);
  for (int j = 0; j < stacks; ++j) {
    for (int i = 0; i < slices; ++i) {
      const uint32_t a = static_cast<uint32_t>(j) * row + static_cast<uint32_t>(i);
      m.indices.insert(m.indices.end(), {a, a + row, a + row + 1, a, a + row + 1, a + 1});
    }
  }
  m.closed_outward = true;
  return m;
}

}  // namespace skytrack::sim
