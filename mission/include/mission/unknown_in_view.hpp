#pragma once
// The volumetric gain of a view (Bircher et al.): unknown cells a sensor at a position could
// see. Shared by the nbvp baseline (its node gain) and the particle strategy (an NBV whose
// view shows nothing unknown any more is not flown to).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "mapping/occupancy_map.hpp"

namespace mission {

class UnknownInView {
 public:
  /// `rays` spread evenly over the sphere (a Fibonacci lattice) up to max_elevation_deg above
  /// the horizontal (90 = the whole sphere), each followed out to range_m and no further than
  /// `box`, the region being explored (as Bircher et al. count only the voxels of their
  /// exploration box): the unknown beyond it is never mapped, and a view at its edge that
  /// counted it would draw the vehicle there round after round.
  UnknownInView(int rays, double range_m, const Eigen::AlignedBox3d& box, double max_elevation_deg = 90.0);

  /// Distinct unknown cells the rays from `p` pass, in the box, before they hit an occupied cell.
  double count(const mapping::OccupancyMap& map, const Eigen::Vector3d& p) const;

 private:
  std::vector<Eigen::Vector3d> directions_;
  double range_m_;
  Eigen::AlignedBox3d box_;
};

}  // namespace mission
