#include "sim_world/mesh.hpp"

#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

#include "require_positive.hpp"

namespace sim_world {

void TriangleMesh::append(const TriangleMesh& other) {
  const int offset = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  // No exact reserve: a world appends thousands of parts, and growth by the part alone would
  // copy the whole mesh on every append.
  for (const auto& t : other.triangles) triangles.push_back(t + Eigen::Vector3i::Constant(offset));
}

Eigen::Vector3d TriangleMesh::normal(std::size_t i) const {
  const auto& t = triangles[i];
  return (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]);
}

double TriangleMesh::area() const {
  double a = 0.0;
  for (std::size_t i = 0; i < triangles.size(); ++i) a += 0.5 * normal(i).norm();
  return a;
}

Eigen::AlignedBox3d TriangleMesh::bounds() const {
  Eigen::AlignedBox3d b;
  for (const auto& v : vertices) b.extend(v);
  return b;
}

namespace {

constexpr const char* kOwner = "sim_world mesh";

// The 8 corners of a unit cube (bit 0: x, bit 1: y, bit 2: z) and its 12 outward triangles.
const int kCubeFaces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                               {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};

TriangleMesh cubeFromCorners(const std::function<Eigen::Vector3d(int)>& corner) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) m.vertices.push_back(corner(i));
  for (const auto& f : kCubeFaces) m.triangles.emplace_back(f[0], f[1], f[2]);
  return m;
}

}  // namespace

TriangleMesh makeBox(const Eigen::AlignedBox3d& box) {
  if (box.isEmpty()) throw std::invalid_argument("sim_world::makeBox: empty box");
  return cubeFromCorners([&](int i) {
    return Eigen::Vector3d((i & 1) ? box.max().x() : box.min().x(),
                           (i & 2) ? box.max().y() : box.min().y(),
                           (i & 4) ? box.max().z() : box.min().z());
  });
}

TriangleMesh makeOrientedBox(const Eigen::Vector3d& centre, const Eigen::Vector3d& half, double yaw) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return cubeFromCorners([&](int i) {
    const Eigen::Vector3d s((i & 1) ? 1.0 : -1.0, (i & 2) ? 1.0 : -1.0, (i & 4) ? 1.0 : -1.0);
    return Eigen::Vector3d(centre + r * s.cwiseProduct(half));
  });
}

TriangleMesh makeCylinder(const Eigen::Vector3d& base, const Eigen::Vector3d& axis, double radius,
                          double length, int segments) {
  requirePositive(radius, kOwner, "cylinder radius");
  requirePositive(length, kOwner, "cylinder length");
  if (segments < 3) throw std::invalid_argument("sim_world::makeCylinder: segments < 3");
  const Eigen::Vector3d w = axis.normalized();
  const Eigen::Vector3d u = w.unitOrthogonal();
  const Eigen::Vector3d v = w.cross(u);
  TriangleMesh m;
  for (int end = 0; end < 2; ++end) {
    for (int i = 0; i < segments; ++i) {
      const double a = 2.0 * M_PI * i / segments;
      m.vertices.push_back(base + end * length * w + radius * (std::cos(a) * u + std::sin(a) * v));
    }
  }
  const int bottom = static_cast<int>(m.vertices.size());
  m.vertices.push_back(base);
  m.vertices.push_back(base + length * w);
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    m.triangles.emplace_back(i, j, segments + i);
    m.triangles.emplace_back(j, segments + j, segments + i);
    m.triangles.emplace_back(bottom, j, i);
    m.triangles.emplace_back(bottom + 1, segments + i, segments + j);
  }
  return m;
}

TriangleMesh makeCone(const Eigen::Vector3d& base, double radius, double height, int segments) {
  requirePositive(radius, kOwner, "cone radius");
  requirePositive(height, kOwner, "cone height");
  if (segments < 3) throw std::invalid_argument("sim_world::makeCone: segments < 3");
  TriangleMesh m;
  for (int i = 0; i < segments; ++i) {
    const double a = 2.0 * M_PI * i / segments;
    m.vertices.push_back(base + Eigen::Vector3d(radius * std::cos(a), radius * std::sin(a), 0.0));
  }
  m.vertices.push_back(base);
  m.vertices.push_back(base + Eigen::Vector3d(0.0, 0.0, height));
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    m.triangles.emplace_back(segments, j, i);
    m.triangles.emplace_back(segments + 1, i, j);
  }
  return m;
}

TriangleMesh makeEllipsoid(const Eigen::Vector3d& centre, const Eigen::Vector3d& radii,
                           int subdivisions) {
  for (int k = 0; k < 3; ++k) requirePositive(radii[k], kOwner, "ellipsoid radius");
  if (subdivisions < 0 || subdivisions > 7)
    throw std::invalid_argument("sim_world::makeEllipsoid: subdivisions must be in [0, 7]");
  // Unit icosahedron, then split every edge at its (re-normalised) midpoint.
  const double p = (1.0 + std::sqrt(5.0)) / 2.0;
  TriangleMesh m;
  for (const auto& v : {Eigen::Vector3d(-1, p, 0), Eigen::Vector3d(1, p, 0), Eigen::Vector3d(-1, -p, 0),
                        Eigen::Vector3d(1, -p, 0), Eigen::Vector3d(0, -1, p), Eigen::Vector3d(0, 1, p),
                        Eigen::Vector3d(0, -1, -p), Eigen::Vector3d(0, 1, -p), Eigen::Vector3d(p, 0, -1),
                        Eigen::Vector3d(p, 0, 1), Eigen::Vector3d(-p, 0, -1), Eigen::Vector3d(-p, 0, 1)})
    m.vertices.push_back(v.normalized());
  const int faces[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                            {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                            {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                            {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (const auto& f : faces) m.triangles.emplace_back(f[0], f[1], f[2]);
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> midpoint;
    auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      m.vertices.push_back((m.vertices[a] + m.vertices[b]).normalized());
      return midpoint[key] = static_cast<int>(m.vertices.size()) - 1;
    };
    std::vector<Eigen::Vector3i> next;
    for (const auto& t : m.triangles) {
      const int ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
      next.emplace_back(t[0], ab, ca);
      next.emplace_back(t[1], bc, ab);
      next.emplace_back(t[2], ca, bc);
      next.emplace_back(ab, bc, ca);
    }
    m.triangles = std::move(next);
  }
  for (auto& v : m.vertices) v = centre + v.cwiseProduct(radii);
  return m;
}

TriangleMesh makeHeightfield(double x0, double y0, double x1, double y1, int nx, int ny,
                             const std::function<double(double, double)>& height) {
  if (nx < 1 || ny < 1 || !(x1 > x0) || !(y1 > y0))
    throw std::invalid_argument("sim_world::makeHeightfield: need x1 > x0, y1 > y0, nx, ny >= 1");
  TriangleMesh m;
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      const double x = x0 + (x1 - x0) * i / nx, y = y0 + (y1 - y0) * j / ny;
      m.vertices.emplace_back(x, y, height(x, y));
    }
  }
  auto id = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      m.triangles.emplace_back(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      m.triangles.emplace_back(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  }
  return m;
}

}  // namespace sim_world
