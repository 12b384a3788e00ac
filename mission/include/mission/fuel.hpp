#pragma once
// The parts of the FUEL strategy (`nbv explore --planner fuel`, mission/src/fuel_strategy.cpp):
// what the active sensor sees from a viewpoint, viewpoints sampled around a frontier cluster,
// FUEL's cost of a leg, and its local refinement. Zhou et al., "FUEL: Fast UAV Exploration
// using Incremental Frontier Structure and Hierarchical Planning", RA-L 2021.
#include <Eigen/Core>
#include <functional>
#include <vector>

#include "config/mission_config.hpp"
#include "mapping/frontier_structure.hpp"
#include "mapping/frontiers.hpp"
#include "planning/flight_limits.hpp"
#include "planning/path_planner.hpp"

namespace mission {

/// What a sensor sees from a pose (position, yaw), as FUEL judges a viewpoint by its camera's
/// frustum and range (perception_utils): for the mission's sensor, whichever it is. A depth
/// camera sees its frustum. A spinning LIDAR sees a band of elevations all round. A planar
/// fan sees a plane; swept round by a turn on arrival (sweepDeg) the downward 270 deg fan
/// sees everything from straight down to its fan's upper edge, so it is judged as that band.
class SensorView {
 public:
  /// A camera looking along its x axis: hfov x vfov about it, mounted as `mount` says.
  static SensorView frustum(double hfov_deg, double vfov_deg, double range_m, const sim_world::MountPose& mount);
  /// Every heading at elevations in [min, max] above the horizontal; `sweep_deg` is the turn
  /// on arrival that makes it so (0: the sensor sees all round by itself).
  static SensorView band(double min_elevation_deg, double max_elevation_deg, double range_m, double sweep_deg);
  /// The mission's sensor (mission.sensor and its section), its range capped by what the map
  /// fuses (mapping.max_range).
  static SensorView of(const config::MissionConfig& config);

  /// Whether `point` lies in the view of a vehicle at `position` facing `yaw`, within range.
  bool sees(const Eigen::Vector3d& position, double yaw, const Eigen::Vector3d& point) const;
  double rangeM() const { return range_m_; }
  /// The turn in place at each viewpoint that the view needs, deg.
  double sweepDeg() const { return sweep_deg_; }

 private:
  bool frustum_ = true;
  double tan_half_h_ = 0.0, tan_half_v_ = 0.0;  ///< frustum
  Eigen::Matrix3d mount_to_body_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d mount_offset_ = Eigen::Vector3d::Zero();  ///< body frame, m
  double min_elevation_ = 0.0, max_elevation_ = 0.0;       ///< band, rad
  double range_m_ = 0.0, sweep_deg_ = 0.0;
};

/// A viewpoint of a frontier cluster: where, facing where, and how many of the cluster's
/// down-sampled cells it sees.
struct FuelViewpoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;  ///< rad
  int visible = 0;   ///< cells
};

/// FUEL's countVisibleCells: the cells in view from (position, yaw) whose line to `position`
/// passes only known free cells of the tracker's grid.
int countVisibleCells(const Eigen::Vector3d& position, double yaw, const std::vector<Eigen::Vector3d>& cells,
                      const SensorView& view, const mapping::FrontierTracker& tracker);

/// FUEL's sampleViewpoints: samples on candidate_rnum + 1 rings of radius candidate_rmin_m to
/// candidate_rmax_m around the cluster's centroid (at its height), every candidate_dphi_deg;
/// a sample where the vehicle is valid (`planner`: in the box, free of occupied and unknown
/// space) faces the mean bearing of the cluster's down-sampled cells and is kept when it sees
/// more than min_visible_cells of them. Best first (most cells seen; ties in sampling order).
std::vector<FuelViewpoint> sampleViewpoints(const mapping::TrackedFrontier& cluster, const config::FuelStrategyParams& params,
                                            const SensorView& view, const planning::PathPlanner& planner,
                                            const mapping::FrontierTracker& tracker);

/// Path lengths through known free space on a coarse grid, as FUEL costs a leg whose straight
/// line is blocked by an A* on a 0.4 m grid (ViewNode::searchPath): a node is open where every
/// map cell within `clearance_m` of it is known free in the tracker's grid (the vehicle fits
/// there), and a move joins two open nodes of the 26 around. Nodes are judged as a search
/// reaches them and kept until forget() says the map changed near them.
class FreeSpaceLengths {
 public:
  /// `box` within the tracker's bounds.
  FreeSpaceLengths(const mapping::FrontierTracker& tracker, const Eigen::AlignedBox3d& box, double step_m,
                   double clearance_m, double resolution_m);
  /// Dijkstra from `source`: the length from it to each target through open nodes (source
  /// and target joined to their nearest open node within one step by a straight line), m;
  /// +infinity where no way was found.
  std::vector<double> lengthsFrom(const Eigen::Vector3d& source, const std::vector<Eigen::Vector3d>& targets);
  /// Judges the nodes and cells near `region` again when next asked (the map changed there).
  void forget(const Eigen::AlignedBox3d& region);
  /// Whether the vehicle fits at the map cell of every point of the segment a-b, a cell apart:
  /// FUEL's raycast in its inflated map, which it tries before a search.
  bool straight(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

 private:
  /// Points on a lattice over the box, each judged (does the vehicle fit there?) when first
  /// asked and kept until forgotten.
  struct Lattice {
    Eigen::Vector3d origin;
    Eigen::Vector3i dims;
    double step;
    std::vector<std::int8_t> state;  ///< per point: 0 not judged, 1 the vehicle fits, -1 not
    Lattice(const Eigen::AlignedBox3d& box, double step);
    long index(const Eigen::Vector3i& c) const;
    bool inside(const Eigen::Vector3i& c) const;
    Eigen::Vector3i coords(long i) const;
    Eigen::Vector3d position(long i) const;
    void forget(const Eigen::AlignedBox3d& region, double reach);
  };
  /// The open node nearest p within one step, or -1.
  long nodeNear(const Eigen::Vector3d& p);
  /// Whether the vehicle fits at point i of `lattice`: every map cell within the clearance of
  /// it known free.
  bool fits(Lattice& lattice, long i);

  const mapping::FrontierTracker& tracker_;
  double clearance_;
  std::vector<Eigen::Vector3d> body_;  ///< offsets of the map cells a point's check looks at
  Lattice nodes_;  ///< the search's, `step_m` apart
  Lattice cells_;  ///< the map's cells, for straight()
};
/// FUEL's ViewNode::computeCost of a leg of `path_length_m` from (from, yaw_from) to (to,
/// yaw_to), s: the larger of the travel time at vmax (plus w_dir times the angle between
/// `motion` and the leg's direction when the vehicle moves, |motion| > 0) and the turn's time
/// at the yaw rate.
double fuelLegCost(double path_length_m, const Eigen::Vector3d& from, double yaw_from, const Eigen::Vector3d& to,
                   double yaw_to, const Eigen::Vector3d& motion, const planning::FlightLimits& limits, double w_dir);

/// FUEL's ATSP (getFullCostMatrix): node 0 the vehicle at points[0] facing yaws[0], moving
/// along `motion`; nodes 1..n viewpoints. cost(0, j) is fuelLegCost with the motion, cost(i, j)
/// between viewpoints without (the vehicle taken to arrive at rest), symmetric; column 0 is
/// zero, so the tour is open. `length(i, j)` gives the legs' path lengths, m.
Eigen::MatrixXd fuelTourCosts(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& yaws,
                              const Eigen::Vector3d& motion, const std::function<double(int i, int j)>& length,
                              const planning::FlightLimits& limits, double w_dir);

/// FUEL's refineLocalTour: one viewpoint from each group in turn (the last group's first only)
/// such that the legs from the vehicle through them cost least; `leg(g, from, to)` costs the
/// leg from viewpoint `from` of group g to `to` of group g + 1 (g = -1, from null: from the
/// vehicle). Dijkstra over the layered graph, solved layer by layer. Returns the index of the
/// chosen viewpoint in each group; empty when a group is empty.
using RefineLeg = std::function<double(int from_group, const FuelViewpoint* from, const FuelViewpoint& to)>;
std::vector<int> refineLocalTour(const std::vector<std::vector<FuelViewpoint>>& groups, const RefineLeg& leg);

}  // namespace mission
