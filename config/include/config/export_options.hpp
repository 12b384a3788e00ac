#pragma once
// The parameters of `nbv plan`'s flight-controller exports (section `export` of the mission
// YAML; the exporters are flight_plan/flight_export.hpp).

namespace config {

/// Whose altitudes the exported positions carry.
enum class AltitudeFrame {
  /// metres above the home position (MAV_FRAME_GLOBAL_RELATIVE_ALT, 3; DJI relativeToStartPoint)
  RelativeToHome,
  /// metres above mean sea level (MAV_FRAME_GLOBAL, 0; DJI EGM96, and WGS84 ellipsoidal heights
  /// in waylines.wpml): a georeferenced cloud's heights through its vertical datum (PROJ),
  /// `--origin`'s altitude as given
  Absolute,
};

/// The autopilot the mission is written for: ArduPilot copters ignore a waypoint's yaw, so
/// for them every waypoint is preceded by a MAV_CMD_CONDITION_YAW to the view's heading.
enum class Autopilot { PX4, ArduPilot };

/// What the vehicle does after the last waypoint.
enum class MissionEnd { ReturnToLaunch, Land };

/// The DJI aircraft a `mission.kmz` is written for (WPML droneEnumValue / droneSubEnumValue,
/// DJI Cloud API "Product Support").
enum class DjiAircraft {
  M350Rtk,  ///< Matrice 350 RTK: 89 / 0
  M300Rtk,  ///< Matrice 300 RTK: 60 / 0
};

/// Its payload (WPML payloadEnumValue, DJI's camera type: Payload SDK E_DjiCameraType).
enum class DjiPayload {
  ZenmuseL2,  ///< 84
  ZenmuseL1,  ///< 51
  ZenmuseP1,  ///< 50
  H20,        ///< 42
  H20T,       ///< 43
  H20N,       ///< 61
};

/// How the route becomes mission items, and the limits it must respect.
struct ExportOptions {
  AltitudeFrame altitude_frame = AltitudeFrame::RelativeToHome;
  Autopilot autopilot = Autopilot::PX4;
  MissionEnd end = MissionEnd::ReturnToLaunch;
  double acceptance_radius = 1.0;  ///< m, a waypoint counts as reached within it; > 0
  double nbv_hold_s = 0.0;         ///< s hovering at each NBV waypoint to scan; >= 0
  double min_altitude_m = 2.0;     ///< lowest waypoint height above home allowed, m
  double max_altitude_m = 120.0;  ///< highest waypoint height above home allowed, m (legal ceiling)
  DjiAircraft dji_aircraft = DjiAircraft::M350Rtk;  ///< mission.kmz's aircraft
  DjiPayload dji_payload = DjiPayload::ZenmuseL2;   ///< and payload (on gimbal port 1)
};

}  // namespace config
