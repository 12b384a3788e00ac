#pragma once
// The parameters of `nbv plan`'s flight-controller exports (section `export` of the mission
// YAML; the exporters are flight_plan/flight_export.hpp).

namespace config {

/// Whose altitudes the exported positions carry.
enum class AltitudeFrame {
  RelativeToHome,  ///< metres above the home position (MAV_FRAME_GLOBAL_RELATIVE_ALT, 3)
  Absolute,  ///< metres in the origin altitude's datum, AMSL for MAVLink (MAV_FRAME_GLOBAL, 0)
};

/// The autopilot the mission is written for: ArduPilot copters ignore a waypoint's yaw, so
/// for them every waypoint is preceded by a MAV_CMD_CONDITION_YAW to the view's heading.
enum class Autopilot { PX4, ArduPilot };

/// What the vehicle does after the last waypoint.
enum class MissionEnd { ReturnToLaunch, Land };

/// How the route becomes mission items, and the limits it must respect.
struct ExportOptions {
  AltitudeFrame altitude_frame = AltitudeFrame::RelativeToHome;
  Autopilot autopilot = Autopilot::PX4;
  MissionEnd end = MissionEnd::ReturnToLaunch;
  double acceptance_radius = 1.0;  ///< m, a waypoint counts as reached within it; > 0
  double nbv_hold_s = 0.0;         ///< s hovering at each NBV waypoint to scan; >= 0
  double min_altitude_m = 2.0;     ///< lowest waypoint height above home allowed, m
  double max_altitude_m = 120.0;  ///< highest waypoint height above home allowed, m (legal ceiling)
};

}  // namespace config
