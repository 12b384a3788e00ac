#pragma once
// The volumetric gain of a view (Bircher et al.): unknown cells a sensor at a position could
// see. Shared by the nbvp baseline (its node gain) and the particle strategy (an NBV whose
// view shows nothing unknown any more is not flown to).
#include <Eigen/Core>
#include <vector>

#include "mapping/occupancy_map.hpp"

namespace mission {

class UnknownInView {
 public:
  /// `rays` spread evenly over the sphere (a Fibonacci lattice) up to max_elevation_deg above
  /// the horizontal (90 = the whole sphere), each followed out to range_m.
  UnknownInView(int rays, double range_m, double max_elevation_deg = 90.0);

  /// Distinct unknown cells the rays from `p` pass before they hit an occupied cell.
  double count(const mapping::OccupancyMap& map, const Eigen::Vector3d& p) const;

 private:
  std::vector<Eigen::Vector3d> directions_;
  double range_m_;
};

}  // namespace mission
