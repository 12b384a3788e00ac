#pragma once
// Test and benchmark helpers: an analytic world of boxes, scanned into an OccupancyMap by
// ray casting from a few sensor origins, and a brute-force voxel collision check.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "mapping/collision_model.hpp"
#include "mapping/occupancy_map.hpp"

namespace synthetic {

struct Box {
  Eigen::Vector3d lo, hi;
};

/// A closed room [lo, hi] (walls, floor and ceiling one `wall` thick, so every beam hits
/// something) with obstacles inside.
struct World {
  Eigen::Vector3d lo, hi;
  std::vector<Box> obstacles;
  double wall = 0.5;

  std::vector<Box> allBoxes() const {
    std::vector<Box> b = obstacles;
    const Eigen::Vector3d w = Eigen::Vector3d::Constant(wall);
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d a = lo - w, c = hi + w;
      c[k] = lo[k];
      b.push_back({a, c});  // the wall below lo[k]
      a = lo - w, c = hi + w;
      a[k] = hi[k];
      b.push_back({a, c});  // the wall above hi[k]
    }
    return b;
  }
};

/// Distance along the ray o + t d (|d| = 1) to the first box, or infinity.
inline double castRay(const std::vector<Box>& boxes, const Eigen::Vector3d& o,
                      const Eigen::Vector3d& d) {
  double best = std::numeric_limits<double>::infinity();
  for (const Box& b : boxes) {
    double t0 = 0.0, t1 = best;
    for (int k = 0; k < 3 && t0 <= t1; ++k) {
      if (std::abs(d[k]) < 1e-12) {
        if (o[k] < b.lo[k] || o[k] > b.hi[k]) t0 = t1 + 1.0;
        continue;
      }
      double u0 = (b.lo[k] - o[k]) / d[k], u1 = (b.hi[k] - o[k]) / d[k];
      if (u0 > u1) std::swap(u0, u1);
      t0 = std::max(t0, u0), t1 = std::min(t1, u1);
    }
    if (t0 <= t1) best = t0;
  }
  return best;
}

/// Scans the world from each origin with `rays` beams spread evenly over the sphere
/// (Fibonacci lattice; only those with direction z <= max_up) and fuses them into `map`.
inline void scanInto(mapping::OccupancyMap& map, const World& world,
                     const std::vector<Eigen::Vector3d>& origins, int rays, double max_up = 1.0) {
  const std::vector<Box> boxes = world.allBoxes();
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (const Eigen::Vector3d& o : origins) {
    mapping::Scan scan;
    scan.origin = o;
    for (int i = 0; i < rays; ++i) {
      const double z = 1.0 - 2.0 * (i + 0.5) / rays, r = std::sqrt(1.0 - z * z);
      if (z > max_up) continue;
      const Eigen::Vector3d d(r * std::cos(golden * i), r * std::sin(golden * i), z);
      const double t = castRay(boxes, o, d);
      // Nudge the end point into the surface so the hit voxel is the obstacle's.
      if (std::isfinite(t)) scan.hits.push_back(o + (t + 1e-3) * d);
    }
    map.insertScan(scan);
  }
}

/// A new map of the given resolution from scanInto.
inline mapping::OccupancyMap scanWorld(const World& world,
                                       const std::vector<Eigen::Vector3d>& origins, int rays,
                                       double resolution, double max_up = 1.0) {
  mapping::OccupancyMap map(resolution);
  scanInto(map, world, origins, rays, max_up);
  return map;
}

/// Random pillars and boxes inside the room, kept off `keep_clear` points.
inline World clutteredRoom(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int obstacles,
                           unsigned seed) {
  World w{lo, hi, {}};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(lo.x(), hi.x()), uy(lo.y(), hi.y()),
      uz(lo.z(), hi.z()), us(0.4, 1.5);
  for (int i = 0; i < obstacles; ++i) {
    const Eigen::Vector3d c(ux(rng), uy(rng), uz(rng));
    const double sx = us(rng), sy = us(rng);
    if (i % 2 == 0) {  // a pillar from floor to ceiling
      w.obstacles.push_back({{c.x() - sx / 2, c.y() - sy / 2, lo.z()},
                             {c.x() + sx / 2, c.y() + sy / 2, hi.z()}});
    } else {  // a floating box
      const double sz = us(rng);
      w.obstacles.push_back({c - Eigen::Vector3d(sx, sy, sz) / 2, c + Eigen::Vector3d(sx, sy, sz) / 2});
    }
  }
  return w;
}

/// Sensor origins on a regular grid at mid height, skipping those inside obstacles.
inline std::vector<Eigen::Vector3d> scanOrigins(const World& w, int nx, int ny, double z) {
  std::vector<Eigen::Vector3d> out;
  const Eigen::Vector3d e = w.hi - w.lo;
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      const Eigen::Vector3d p(w.lo.x() + e.x() * (i + 0.5) / nx, w.lo.y() + e.y() * (j + 0.5) / ny, z);
      bool inside = false;
      for (const Box& b : w.obstacles) {
        inside |= (p.array() >= b.lo.array() - 0.3).all() && (p.array() <= b.hi.array() + 0.3).all();
      }
      if (!inside) out.push_back(p);
    }
  }
  return out;
}

/// Brute force: does the inflated vehicle at p overlap (by more than `shrink` m) any voxel
/// that is occupied, or unknown when pessimistic? Voxels are enumerated one by one.
inline bool bruteForceCollides(const mapping::OccupancyMap& map, const mapping::VehicleShape& shape,
                               mapping::UnknownPolicy policy, const Eigen::Vector3d& p,
                               double grow = 0.0) {
  const double res = map.resolution();
  const Eigen::Vector3d half = shape.inflatedHalfExtents().array() + grow;
  const Eigen::Vector3d lo = p - half, hi = p + half;
  auto cell = [&](double v) { return std::floor(v / res); };
  for (double ix = cell(lo.x()); ix <= cell(hi.x()); ++ix) {
    for (double iy = cell(lo.y()); iy <= cell(hi.y()); ++iy) {
      for (double iz = cell(lo.z()); iz <= cell(hi.z()); ++iz) {
        const Eigen::Vector3d clo(ix * res, iy * res, iz * res);
        const Eigen::Vector3d chi = clo.array() + res;
        bool overlaps = false;
        const Eigen::Vector3d q = p.cwiseMax(clo).cwiseMin(chi);
        switch (shape.kind) {
          case mapping::VehicleShape::Kind::Sphere:
            overlaps = (q - p).norm() < half.x();
            break;
          case mapping::VehicleShape::Kind::Box:
            overlaps = (clo.array() < hi.array()).all() && (chi.array() > lo.array()).all();
            break;
          case mapping::VehicleShape::Kind::Cylinder:
            overlaps = (q - p).head<2>().norm() < half.x() && clo.z() < hi.z() && chi.z() > lo.z();
            break;
        }
        if (!overlaps) continue;
        const mapping::Occupancy o = map.occupancy(0.5 * (clo + chi));
        if (o == mapping::Occupancy::Occupied) return true;
        if (o == mapping::Occupancy::Unknown && policy == mapping::UnknownPolicy::Pessimistic) {
          return true;
        }
      }
    }
  }
  return false;
}

}  // namespace synthetic
