#pragma once
// DJI's waypoint missions: the KMZ that DJI Pilot 2 imports (Matrice 300/350 RTK and their
// Zenmuse payloads), in DJI's public WPML format (DJI Cloud API, "DJI WPML": template.kml,
// waylines.wpml, common elements).
#include <filesystem>
#include <string>

#include "config/export_options.hpp"
#include "flight_plan/flight_export.hpp"

namespace flight_plan {

namespace wpml {
inline constexpr const char* kNamespace = "http://www.dji.com/wpmz/1.0.2";
inline constexpr const char* kTemplateEntry = "wpmz/template.kml";
inline constexpr const char* kWaylinesEntry = "wpmz/waylines.wpml";
/// WPML's enum values for the options (droneEnumValue, droneSubEnumValue, payloadEnumValue).
int droneEnumValue(config::DjiAircraft aircraft);
int droneSubEnumValue(config::DjiAircraft aircraft);
int payloadEnumValue(config::DjiPayload payload);
}  // namespace wpml

/// The two documents of a plan's KMZ. The route's waypoints become the wayline's waypoints
/// in flying order, except those where the route turns in place (the NBV's view sweep, a hover
/// until facing the gap): those are the actions of the waypoint they turn at (rotateYaw to
/// each heading the route turns through, in its direction), after a gimbalRotate that pitches
/// the payload toward the NBV's gap and a hover of export.nbv_hold_s. Each waypoint flies at
/// the route's vmax, its heading the route's (smoothTransition), stopping at it.
/// Heights: altitude_frame relative_to_home → heightMode / executeHeightMode
/// relativeToStartPoint, metres above home; absolute → heightMode EGM96 (metres above mean sea
/// level) and executeHeightMode WGS84 (the ellipsoidal heights, EGM96 + PROJ's undulation).
/// missionConfig: flyToWaylineMode safely, finishAction goHome (autoLand for end: land, the
/// last waypoint being above home), exitOnRCLost executeLostAction with executeRCLostAction
/// goBack, takeOffSecurityHeight the start's height above home (within WPML's [2, 1500] m),
/// globalTransitionalSpeed vmax (at most WPML's 15 m/s), globalRTHHeight (waylines.wpml) the
/// highest waypoint's height above home, droneInfo and payloadInfo from the options.
/// Throws std::invalid_argument as missionItems does.
struct WpmlDocuments {
  std::string template_kml;
  std::string waylines_wpml;
};
WpmlDocuments wpmlDocuments(const FlightPlan& plan, const config::ExportOptions& options);

/// mission.kmz: a zip (libzip) of wpmz/template.kml and wpmz/waylines.wpml, written
/// atomically; std::runtime_error naming the file when it cannot be written.
void writeDjiKmz(const std::filesystem::path& path, const FlightPlan& plan, const config::ExportOptions& options);

}  // namespace flight_plan
