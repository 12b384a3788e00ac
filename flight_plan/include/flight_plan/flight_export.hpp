#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "config/export_options.hpp"
#include "flight_plan/geodetic.hpp"
#include "flight_plan/georeference.hpp"
#include "planning/flight_limits.hpp"
#include "planning/route.hpp"

/// Exports of a planned route to flight controllers and map viewers: QGroundControl `.plan`,
/// the MAVLink waypoint list (`QGC WPL 110`), KML and GeoJSON; and the checks a route must
/// pass before it is handed to a vehicle.
namespace flight_plan {

/// The MAVLink enum values the exports use (common.xml).
namespace mav {
inline constexpr int kFrameGlobal = 0;             ///< MAV_FRAME_GLOBAL: altitude AMSL
inline constexpr int kFrameMission = 2;            ///< MAV_FRAME_MISSION: not a position
inline constexpr int kFrameGlobalRelativeAlt = 3;  ///< MAV_FRAME_GLOBAL_RELATIVE_ALT: above home
inline constexpr int kCmdNavWaypoint = 16;
inline constexpr int kCmdNavReturnToLaunch = 20;
inline constexpr int kCmdNavLand = 21;
inline constexpr int kCmdNavTakeoff = 22;
inline constexpr int kCmdConditionYaw = 115;
inline constexpr int kCmdDoChangeSpeed = 178;
inline constexpr int kAutopilotArduPilot = 3;  ///< MAV_AUTOPILOT_ARDUPILOTMEGA
inline constexpr int kAutopilotPx4 = 12;       ///< MAV_AUTOPILOT_PX4
inline constexpr int kTypeQuadrotor = 2;       ///< MAV_TYPE_QUADROTOR
}  // namespace mav

/// One MAVLink MISSION_ITEM, as both the `.plan` and the waypoint list store it.
struct MissionItem {
  int command = 0;                 ///< MAV_CMD
  int frame = mav::kFrameMission;  ///< MAV_FRAME
  std::array<double, 7>
      params{};  ///< param1..4, then latitude (deg), longitude (deg), altitude (m)
  bool autocontinue = true;

  bool operator==(const MissionItem& o) const {
    return command == o.command && frame == o.frame && params == o.params &&
           autocontinue == o.autocontinue;
  }
};

/// A route ready for export: local ENU positions and the geography to place them.
struct FlightPlan {
  planning::Route route;  ///< flying order; waypoint 0 is the start, hovered at after take-off
  Eigen::AlignedBox3d geofence;  ///< the mapping box, ENU m: the inclusion fence
  Eigen::Vector3d home;          ///< take-off and landing point on the ground, ENU m
  LocalFrame frame;              ///< where the ENU frame lies on the earth
  /// The limits the route was timed for: vmax becomes the mission's cruise speed, the yaw
  /// rate that of ArduPilot's yaw commands.
  planning::FlightLimits limits;
  /// The datum of the frame's altitudes, for absolute altitudes (AMSL, EGM96); null: the
  /// origin's altitude is taken as above mean sea level, as given (`--origin`).
  std::shared_ptr<const VerticalDatum> heights;
  /// Where the local frame lies (CRS, file origin), in words, for the map viewers' exports.
  std::string frame_note;
  /// Each NBV's gap by rank, ENU m: DJI's gimbal pitches toward it.
  std::map<int, Eigen::Vector3d> gaps;
};

/// The mission items of a plan, home excluded: a take-off above home to the start's height,
/// a speed change to the route's vmax, one MAV_CMD_NAV_WAYPOINT per route waypoint (yaw as
/// compass heading), then return to launch or a landing at home. Throws std::invalid_argument
/// on an empty route, an inverted or flat geofence, non-finite positions, bad limits or
/// options.
/// A route waypoint at the same position as the one before is a turn in place (the NBV's
/// view sweep, planning::withTurnsAtViews, in steps of at most 90°): its waypoint is held for
/// the step's time (param1), so that the vehicle turns there before it flies on. PX4 turns to
/// the waypoint's yaw (param4) during the hold (it yaws at MPC_YAWRAUTO_MAX, which must not be
/// below the planning yaw rate); ArduPilot, which ignores param4, gets a MAV_CMD_CONDITION_YAW
/// before it: absolute heading (param4 0), the route's yaw rate (param2), the turn's direction
/// (param3: -1 counter-clockwise, 1 clockwise), run by ArduCopter during the held waypoint.
std::vector<MissionItem> missionItems(const FlightPlan& plan, const config::ExportOptions& options);

/// The planned home position as a MAVLink item (MAV_CMD_NAV_WAYPOINT, MAV_FRAME_GLOBAL):
/// the waypoint list's item 0.
MissionItem homeItem(const FlightPlan& plan);

/// QGroundControl plan (JSON, docs: QGroundControl dev guide, "Plan File Format"): mission
/// version 2 with the items of missionItems(), the geofence box as an inclusion polygon
/// (clockwise), no rally points. Written atomically; std::runtime_error naming the file.
void writeQgcPlan(const std::filesystem::path& path, const FlightPlan& plan,
                  const config::ExportOptions& options);

/// The MAVLink plain-text mission (`QGC WPL 110`): item 0 is home, then missionItems();
/// tab-separated `index current frame command p1 p2 p3 p4 lat lon alt autocontinue`.
void writeWaypointList(const std::filesystem::path& path, const FlightPlan& plan,
                       const config::ExportOptions& options);

/// Reads a `QGC WPL 110` file back: every item, home (item 0) included. Throws
/// std::runtime_error naming the file and line on anything malformed.
std::vector<MissionItem> readWaypointList(const std::filesystem::path& path);

/// The route for a map viewer (KML 2.2, Google Earth, GIS): the route as a LineString, one
/// placemark per NBV waypoint (rank, heading, arrival time), home, and the geofence. The
/// altitude mode follows `options.altitude_frame` and is stated in the document:
/// relativeToGround (height above home, taken as the ground everywhere) or absolute.
void writeKml(const std::filesystem::path& path, const FlightPlan& plan,
              const config::ExportOptions& options);

/// The same as GeoJSON (RFC 7946): a FeatureCollection of the route (LineString), NBV
/// waypoints and home (Points) and the geofence (Polygon, counter-clockwise). Positions are
/// [lon, lat, alt] with alt in the origin altitude's datum, as RFC 7946 wants an absolute
/// height; each point's `height_above_home_m` property gives the relative one.
void writeGeoJson(const std::filesystem::path& path, const FlightPlan& plan,
                  const config::ExportOptions& options);

/// File names writeFlightExports() uses in its folder.
inline constexpr const char* kQgcPlanFile = "mission.plan";
inline constexpr const char* kWaypointListFile = "mission.waypoints";
inline constexpr const char* kKmlFile = "mission.kml";
inline constexpr const char* kGeoJsonFile = "mission.geojson";
inline constexpr const char* kDjiKmzFile = "mission.kmz";

/// Every file writeFlightExports() writes.
inline constexpr const char* kFlightExportFiles[] = {kQgcPlanFile, kWaypointListFile, kKmlFile, kGeoJsonFile,
                                                    kDjiKmzFile};

/// Writes all the exports into `folder` (created if missing), each atomically.
void writeFlightExports(const std::filesystem::path& folder, const FlightPlan& plan,
                        const config::ExportOptions& options);

/// One reason a route must not be flown as it is.
struct Violation {
  enum class Kind {
    OutsideGeofence,
    HomeOutsideGeofence,
    BelowMinAltitude,
    AboveMaxAltitude,
    OverBudget
  };
  Kind kind;
  std::optional<std::size_t> waypoint;  ///< the offending route waypoint, where there is one
  std::string message;                  ///< says what, where and by how much
};

/// Every reason the plan must not be flown: waypoints outside the geofence box (the box is
/// convex, so legs between inside waypoints stay inside), home outside it horizontally,
/// waypoint heights above home outside the options' [min, max] (as exported, over the
/// ellipsoid), and the route's flight time plus NBV holds over `flight_time_budget_s` (the
/// battery's time less reserve, take-off and landing). Empty when the plan may be flown.
/// Collision freedom in the map is the planner's check, not this one.
std::vector<Violation> checkFlightPlan(const FlightPlan& plan, const config::ExportOptions& options,
                                       double flight_time_budget_s);

/// Throws std::invalid_argument listing every violation, one per line, if there is any.
void requireFlyable(const FlightPlan& plan, const config::ExportOptions& options,
                    double flight_time_budget_s);

}  // namespace flight_plan
