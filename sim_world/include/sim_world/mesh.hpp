#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>
#include <vector>

namespace sim_world {

/// An indexed triangle mesh in metres. Triangles are counter-clockwise seen from outside, so
/// (v1 - v0) x (v2 - v0) is the outward normal; the closed shapes below are watertight, which
/// lets the world tell solid from free space by counting crossings.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;

  void append(const TriangleMesh& other);
  /// Unnormalised outward normal of triangle i (length = twice its area).
  Eigen::Vector3d normal(std::size_t i) const;
  double area() const;
  Eigen::AlignedBox3d bounds() const;
};

// Closed primitives, outward oriented. `segments` is the tessellation around an axis.

TriangleMesh makeBox(const Eigen::AlignedBox3d& box);
/// A box of half extents `half` centred at `centre`, turned by `yaw` about +z.
TriangleMesh makeOrientedBox(const Eigen::Vector3d& centre, const Eigen::Vector3d& half, double yaw);
/// A closed cylinder from `base` along `axis` (any length, normalised inside) of `length`.
TriangleMesh makeCylinder(const Eigen::Vector3d& base, const Eigen::Vector3d& axis, double radius,
                          double length, int segments = 16);
/// A closed upright cone, base disc at `base` (z up).
TriangleMesh makeCone(const Eigen::Vector3d& base, double radius, double height, int segments = 16);
/// An ellipsoid from a subdivided icosahedron (20 * 4^subdivisions faces), vertices on the surface.
TriangleMesh makeEllipsoid(const Eigen::Vector3d& centre, const Eigen::Vector3d& radii,
                           int subdivisions = 2);
/// An open terrain surface z = height(x, y) over [x0, x1] x [y0, y1] on an nx x ny grid,
/// normals up: everything below it counts as solid ground.
TriangleMesh makeHeightfield(double x0, double y0, double x1, double y1, int nx, int ny,
                             const std::function<double(double, double)>& height);

}  // namespace sim_world
