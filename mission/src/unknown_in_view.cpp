#include "mission/unknown_in_view.hpp"

#include <cmath>
#include <cstdint>
#include <unordered_set>

namespace mission {

namespace {

std::uint64_t cellKey(const Eigen::Vector3d& q, double cell) {
  const auto c = [&](double v) { return static_cast<std::uint64_t>(std::floor(v / cell) + (1 << 20)); };
  return (c(q.x()) << 42) | (c(q.y()) << 21) | c(q.z());
}

}  // namespace

UnknownInView::UnknownInView(int rays, double range_m, const Eigen::AlignedBox3d& box, double max_elevation_deg)
    : range_m_(range_m), box_(box) {
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  const double top = std::sin(max_elevation_deg * M_PI / 180.0);
  for (int i = 0; i < rays; ++i) {
    const double z = top - (top + 1.0) * (i + 0.5) / rays;
    const double r = std::sqrt(1.0 - z * z);
    directions_.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
}

double UnknownInView::count(const mapping::OccupancyMap& map, const Eigen::Vector3d& p) const {
  const double step = map.resolution();
  std::unordered_set<std::uint64_t> seen;
  for (const Eigen::Vector3d& d : directions_) {
    for (double r = step; r < range_m_; r += step) {
      const Eigen::Vector3d q = p + r * d;
      if (!box_.contains(q)) break;  // the box is convex: the ray does not come back
      const mapping::Occupancy occ = map.occupancy(q);
      if (occ == mapping::Occupancy::Occupied) break;
      if (occ == mapping::Occupancy::Unknown) seen.insert(cellKey(q, step));
    }
  }
  return static_cast<double>(seen.size());
}

}  // namespace mission
