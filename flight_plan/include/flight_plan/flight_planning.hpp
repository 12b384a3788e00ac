#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "flight_plan/flight_export.hpp"
#include "flight_plan/geodetic.hpp"
#include "flight_plan/georeference.hpp"
#include "config/mission_config.hpp"
#include "nbv/generator.hpp"
#include "planning/route_planner.hpp"

/// `nbv plan`: the next flight planned from a recorded cloud (issue 8). The cloud becomes an
/// occupied-only map (a file has no sensor origins, so nothing is known free: planning
/// treats unknown space as free, and the vehicle's safety margin keeps the clearance), the
/// particles find its gaps, and the route visits the best of them under the flight-time
/// budget and ends back at the start, above home.
namespace flight_plan {

/// The frame `--bbox` and `--start` are given in (`--bbox-crs`).
enum class InputFrame {
  File,   ///< the cloud file's coordinates (its CRS where it has one)
  Local,  ///< the plan's local ENU frame (the outputs' coordinates)
};

/// What to plan.
struct PlanRequest {
  /// The recorded cloud (.pcd .ply .xyz .txt .csv .las .laz): in a local frame (metres), or in a
  /// CRS the LAS header or `crs` names.
  std::string cloud;
  /// The cloud's CRS for PROJ ("EPSG:28992", "EPSG:2260+6360", WKT), given for any format;
  /// over a LAS header's. None: the header's, if any.
  std::optional<std::string> crs;
  /// The frame of `box` and `start`.
  InputFrame input_frame = InputFrame::File;
  /// The mapping box (in `input_frame`); none: the cloud's bounds, `box_margin_m` wider and
  /// lower, and `ceiling_m` above its highest point.
  std::optional<Eigen::AlignedBox3d> box;
  double box_margin_m = 2.0;  ///< derived box: added on every side and below the floor, m (> 0)
  double ceiling_m = 15.0;    ///< derived box: headroom above the highest point, m (> 0)
  /// Where the route starts and ends (in the air, after take-off); none: above the box's
  /// minimum corner (inset by the vehicle's size), `mission.takeoff_altitude_m` over the
  /// highest point in that column (the cloud's lowest point where the column has none),
  /// kept under the ceiling. Home is the ground under the start, found the same way.
  std::optional<Eigen::Vector3d> start;
  /// Where the file's point (0, 0, 0) lies on the earth, for a cloud without a CRS; none and no
  /// CRS: no exports. A georeferenced cloud is placed by its CRS (both is an error).
  std::optional<GeodeticOrigin> origin;
  config::MissionConfig config;                  ///< every module's parameters (the mission YAML)
};

/// An NBV left out of the flight, and why.
struct DroppedView {
  int rank = 0;
  double gain = 0.0;
  std::string reason;
};

/// Where the plan's local frame lies: in the cloud file, and on the earth. Every output
/// carries it (cloudFrameJson).
struct CloudFrame {
  /// File coordinates (CRS units) of the local origin: without a CRS, local = file − this.
  Eigen::Vector3d file_origin = Eigen::Vector3d::Zero();
  std::string crs;              ///< the CRS's name; empty: none
  std::string crs_source;       ///< "LAS GeoTIFF keys", "LAS OGC WKT VLR" or "--crs"
  std::string transformation;   ///< PROJ's operation to WGS 84
  double accuracy_m = -1.0;     ///< its stated accuracy, m (< 0: exact or unknown)
  std::string vertical_datum;   ///< the heights' datum
  std::optional<GeodeticOrigin> origin;  ///< WGS-84 position of the local origin; none: not placed
  std::string mapping;          ///< how file coordinates become local ones, in words
};

/// {"file_origin", "crs", "crs_source", "transformation", "accuracy_m", "vertical_datum",
/// "origin": {"lat", "lon", "alt"} or null, "mapping"}.
nlohmann::json cloudFrameJson(const CloudFrame& frame);

/// The planned flight.
struct PlannedFlight {
  CloudFrame frame;         ///< where the local frame lies
  Eigen::AlignedBox3d box;  ///< the mapping box used (given or derived), local ENU m
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  ///< first and last route waypoint
  Eigen::Vector3d home = Eigen::Vector3d::Zero();   ///< take-off and landing, on the ground
  std::size_t cloud_points = 0;                     ///< points of the cloud inside the box
  std::vector<Eigen::Vector3f> cloud;               ///< those points
  std::vector<Eigen::Vector3f> colliders;           ///< the collider cloud the particles hit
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
  /// altitude checks when the cloud is not placed on the earth).
  std::optional<FlightPlan> flight;
  bool placed() const { return frame.origin.has_value(); }
};

/// Runs the pipeline. Throws std::invalid_argument naming the value for a bad request: a box
/// inverted or flat, a start outside the box or in an obstacle, a budget too short for any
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
/// `--bbox-crs file|local`; std::invalid_argument quoting the text otherwise.
InputFrame parseInputFrame(std::string_view text);

/// nbvs.json: {"backend", "steps", "converged", "compute_ms", "nbvs": [...]}.
nlohmann::json nbvsJson(const nbv::NbvResult& result);
/// plan_summary.json: box, start, home, budget, flight time, dropped NBVs and why, the
/// unknown-space policy, the violations, the files written.
nlohmann::json planSummaryJson(const PlannedFlight& flight, const PlanRequest& request);

/// Writes into `dir` (created), each file atomically: nbvs.json, route.json,
/// plan_summary.json, report.html and, when the cloud is placed on the earth (a CRS or
/// `--origin`), mission.plan, mission.waypoints, mission.kml, mission.geojson and mission.kmz.
void writePlanOutputs(const std::filesystem::path& dir, const PlannedFlight& flight,
                      const PlanRequest& request);

}  // namespace flight_plan
