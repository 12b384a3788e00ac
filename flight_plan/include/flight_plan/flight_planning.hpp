#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "flight_plan/flight_export.hpp"
#include "flight_plan/geodetic.hpp"
#include "mapping/occupancy_map.hpp"
#include "config/mission_config.hpp"
#include "nbv/generator.hpp"
#include "planning/route_planner.hpp"

/// `nbv plan`: the next flight planned from a recorded cloud (issue 8). The cloud becomes an
/// occupied-only map (a file has no sensor origins, so nothing is known free: planning
/// treats unknown space as free, and the vehicle's safety margin keeps the clearance), the
/// particles find its gaps, and the route visits the best of them under the flight-time
/// budget and ends back at the start, above home.
namespace flight_plan {

/// What to plan.
struct PlanRequest {
  std::string cloud;  ///< the recorded cloud (.pcd .ply .xyz .txt .csv .las), ENU m
  /// The mapping box, ENU m; none: the cloud's bounds, `box_margin_m` wider and lower, and
  /// `ceiling_m` above its highest point.
  std::optional<Eigen::AlignedBox3d> box;
  double box_margin_m = 2.0;  ///< derived box: added on every side and below the floor, m (> 0)
  double ceiling_m = 15.0;    ///< derived box: headroom above the highest point, m (> 0)
  /// Where the route starts and ends (in the air, after take-off); none: above the box's
  /// minimum corner (inset by the vehicle's size), `mission.takeoff_altitude_m` over the
  /// highest point in that column (the cloud's lowest point where the column has none),
  /// kept under the ceiling. Home is the ground under the start, found the same way.
  std::optional<Eigen::Vector3d> start;
  std::optional<GeodeticOrigin> origin;  ///< where ENU lies on the earth; none: no exports
  config::MissionConfig config;                  ///< every module's parameters (the mission YAML)
};

/// An NBV left out of the flight, and why.
struct DroppedView {
  int rank = 0;
  double gain = 0.0;
  std::string reason;
};

/// The planned flight.
struct PlannedFlight {
  Eigen::AlignedBox3d box;  ///< the mapping box used (given or derived)
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  ///< first and last route waypoint
  Eigen::Vector3d home = Eigen::Vector3d::Zero();   ///< take-off and landing, on the ground
  std::size_t cloud_points = 0;                     ///< points of the cloud inside the box
  std::vector<Eigen::Vector3f> cloud;               ///< those points
  std::vector<Eigen::Vector3f> colliders;           ///< the collider cloud the particles hit
  std::shared_ptr<mapping::OccupancyMap> map;       ///< the cloud's occupied cells (map.bt)
  std::vector<nbv::GainCell> gain_cells;            ///< G_IG's non-zero cells
  float gain_cell_size = 0.0F;                      ///< horizontal gain-cell edge, m
  nbv::NbvResult nbvs;                              ///< every NBV the particles found
  planning::RoutePlan route;       ///< the flown route, home leg included; `dropped` from planning
  std::vector<DroppedView> dropped;  ///< NBVs not flown: gain, unreachable, over budget
  double budget_s = 0.0;           ///< route time allowed: budget − reserve − take-off − landing
  double takeoff_s = 0.0;          ///< climb from home to the start, s
  double landing_s = 0.0;          ///< descent from the start to home, s
  double flight_time_s = 0.0;      ///< take-off + route (with NBV holds) + landing, s
  std::vector<Violation> violations;  ///< checkFlightPlan's findings (empty: flyable)
  /// The exports' input (always set by planFlight; its frame is the origin, or 0,0,0 for the
  /// altitude checks when there is none).
  std::optional<FlightPlan> flight;
};

/// Runs the pipeline. A start in an obstacle is moved to the nearest free position within
/// world.home_search_radius_m (logged). Throws std::invalid_argument naming the value for a
/// bad request: a box inverted or flat, a start outside the box or in an obstacle with no free
/// position within reach, a budget too short for any
/// NBV, a route outside the altitude limits or the geofence; std::runtime_error for the cloud
/// file (unreadable, no point in the box) and when no NBV is worth a flight.
PlannedFlight planFlight(const PlanRequest& request);

/// "a,b,c[,...]" with exactly `count` finite numbers; std::invalid_argument quoting `what`
/// and the text otherwise.
std::vector<double> parseNumberList(std::string_view text, std::size_t count, const char* what);
/// `--bbox xmin,ymin,zmin,xmax,ymax,zmax`: six numbers; inverted or flat: std::invalid_argument.
Eigen::AlignedBox3d parseBox(std::string_view text);
/// `--start x,y,z`.
Eigen::Vector3d parsePosition(std::string_view text);

/// nbvs.json: {"backend", "steps", "converged", "compute_ms", "nbvs": [...]}.
nlohmann::json nbvsJson(const nbv::NbvResult& result);
/// plan_summary.json: box, start, home, budget, flight time, dropped NBVs and why, the
/// unknown-space policy, the violations, the files written.
nlohmann::json planSummaryJson(const PlannedFlight& flight, const PlanRequest& request);

/// Writes into `dir` (created), each file atomically: nbvs.json, route.json,
/// plan_summary.json, map.bt (the cloud's OctoMap: occupied cells, as octovis opens it),
/// report.html and, with an origin, mission.plan, mission.waypoints,
/// mission.kml and mission.geojson.
void writePlanOutputs(const std::filesystem::path& dir, const PlannedFlight& flight,
                      const PlanRequest& request);

}  // namespace flight_plan
