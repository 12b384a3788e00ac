#pragma once
// Simulated scans for the mapping tests and benchmarks: a 1081-beam LIDAR fan over a scene of
// ground plane z = 0 and a few boxes, intersected analytically.
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "mapping/occupancy_map.hpp"

namespace mapping::test {

/// Distance along unit direction d from o to the ground z = 0 or an axis-aligned box, or
/// infinity when the beam hits nothing.
inline double castScene(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t = d.z() < -1e-9 ? -o.z() / d.z() : INFINITY;
  static const Eigen::AlignedBox3d boxes[] = {
      {Eigen::Vector3d(6, -3, 0), Eigen::Vector3d(10, 3, 6)},
      {Eigen::Vector3d(-12, 4, 0), Eigen::Vector3d(-8, 9, 12)},
      {Eigen::Vector3d(-4, -14, 0), Eigen::Vector3d(3, -10, 3)}};
  for (const auto& b : boxes) {
    double lo = 0.0, hi = t;
    bool hit = true;
    for (int i = 0; i < 3 && hit; ++i) {
      if (std::abs(d[i]) < 1e-12) {
        hit = o[i] >= b.min()[i] && o[i] <= b.max()[i];
        continue;
      }
      double a = (b.min()[i] - o[i]) / d[i], c = (b.max()[i] - o[i]) / d[i];
      if (a > c) std::swap(a, c);
      lo = std::max(lo, a);
      hi = std::min(hi, c);
      hit = lo <= hi;
    }
    if (hit && lo < t) t = lo;
  }
  return t;
}

/// A 1081-beam, 270 degree fan about the axis `yaw`-rotated, tilted down by `tilt`, from
/// `origin`. Beams that hit nothing within `sensor_range` become misses at that range.
inline Scan fanScan(const Eigen::Vector3d& origin, double yaw, double tilt, double sensor_range,
                    int beams = 1081) {
  Scan s;
  s.origin = origin;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY()))
                                .toRotationMatrix();
  for (int i = 0; i < beams; ++i) {
    const double a = -0.75 * M_PI + 1.5 * M_PI * i / (beams - 1);
    // Fan in the local x-z plane (a vertical push-broom sweep when tilt = 0).
    const Eigen::Vector3d d = R * Eigen::Vector3d(std::cos(a), 0.0, std::sin(a));
    const double t = castScene(origin, d);
    if (t <= sensor_range) {
      s.hits.push_back(origin + t * d);
    } else {
      s.misses.push_back(origin + sensor_range * d);
    }
  }
  return s;
}

/// A flight of `count` fans along a line, yawing as it goes (deterministic for a seed).
inline std::vector<Scan> flight(int count, unsigned seed, double sensor_range = 40.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  std::vector<Scan> scans;
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector3d o(-10.0 + 0.8 * k + jitter(rng), 2.0 * std::sin(0.3 * k), 4.0 + jitter(rng));
    scans.push_back(fanScan(o, 0.37 * k, 0.2 * std::sin(0.5 * k), sensor_range));
  }
  return scans;
}

}  // namespace mapping::test
