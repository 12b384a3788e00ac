#pragma once
// Internal to flight_plan's exporters (flight_export.cpp, dji_mission.cpp): the checks of a
// plan, how ENU positions are placed on the earth, rounding, XML text.
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "config/export_options.hpp"
#include "file_formats/number_text.hpp"
#include "flight_plan/flight_export.hpp"

namespace flight_plan::detail {

using file_formats::formatNumber;

constexpr double kRadToDeg = 180.0 / M_PI;

inline void requireFinite(const Eigen::Vector3d& v, const std::string& what) {
  if (!v.allFinite()) throw std::invalid_argument("flight export: " + what + " is not finite");
}

/// value > 0, or >= 0 where zero is allowed.
inline void requirePositive(double value, const char* name, bool zero_allowed = false) {
  if (!std::isfinite(value) || value < 0.0 || (!zero_allowed && value == 0.0)) {
    throw std::invalid_argument(std::string("flight export: ") + name + " must be " +
                                (zero_allowed ? ">= 0" : "> 0") + ", got " + formatNumber(value));
  }
}

/// Throws std::invalid_argument naming what is wrong with the plan or the options.
inline void validate(const FlightPlan& plan, const config::ExportOptions& options) {
  if (plan.route.waypoints.empty()) throw std::invalid_argument("flight export: route is empty");
  for (std::size_t i = 0; i < plan.route.waypoints.size(); ++i) {
    const planning::Waypoint& w = plan.route.waypoints[i];
    requireFinite(w.position, "waypoint " + std::to_string(i) + " position");
    if (!std::isfinite(w.yaw)) {
      throw std::invalid_argument("flight export: waypoint " + std::to_string(i) +
                                  " yaw is not finite");
    }
  }
  requireFinite(plan.home, "home position");
  requireFinite(plan.geofence.min(), "geofence minimum corner");
  requireFinite(plan.geofence.max(), "geofence maximum corner");
  if ((plan.geofence.sizes().array() <= 0.0).any()) {
    std::ostringstream s;
    s << "flight export: geofence box is inverted or flat: min (" << plan.geofence.min().transpose()
      << "), max (" << plan.geofence.max().transpose() << ")";
    throw std::invalid_argument(s.str());
  }
  requirePositive(plan.limits.vmax, "limits.vmax");
  requirePositive(plan.limits.yaw_rate, "limits.yaw_rate");
  requirePositive(options.acceptance_radius, "acceptance_radius");
  requirePositive(options.nbv_hold_s, "nbv_hold_s", /*zero_allowed=*/true);
  if (!(options.min_altitude_m < options.max_altitude_m) ||
      !std::isfinite(options.min_altitude_m) || !std::isfinite(options.max_altitude_m)) {
    throw std::invalid_argument(
        "flight export: min_altitude_m (" + formatNumber(options.min_altitude_m) +
        ") must be below max_altitude_m (" + formatNumber(options.max_altitude_m) + ")");
  }
}

/// Places ENU positions on the earth with the altitudes of the chosen frame.
class Placement {
 public:
  /// `to_amsl`: absolute altitudes above mean sea level (else in the frame's own datum).
  Placement(const FlightPlan& plan, config::AltitudeFrame frame, bool to_amsl = true)
      : plan_(plan),
        home_(plan.frame.toGeodetic(plan.home)),
        relative_(frame == config::AltitudeFrame::RelativeToHome),
        to_amsl_(to_amsl) {}

  int mavFrame() const { return relative_ ? mav::kFrameGlobalRelativeAlt : mav::kFrameGlobal; }
  const GeodeticPosition& home() const { return home_; }

  bool relative() const { return relative_; }

  /// The position in the export's frame: latitude, longitude, altitude (above home, or
  /// above mean sea level: EGM96 through the frame's vertical datum).
  GeodeticPosition place(const Eigen::Vector3d& enu) const {
    GeodeticPosition g = plan_.frame.toGeodetic(enu);
    if (relative_) {
      g.alt -= home_.alt;
    } else if (plan_.heights && to_amsl_) {
      g.alt = plan_.heights->egm96Height(g);
    }
    return g;
  }

  /// Height above home as the autopilot measures it (along the ellipsoid's normal), m.
  double heightAboveHome(const Eigen::Vector3d& enu) const {
    return plan_.frame.toGeodetic(enu).alt - home_.alt;
  }

  /// An item at a position: params 5..7 from `at`, 1..4 given.
  MissionItem item(int command, const GeodeticPosition& at, std::array<double, 4> p) const {
    return MissionItem{command, mavFrame(), {p[0], p[1], p[2], p[3], at.lat, at.lon, at.alt}, true};
  }

 private:
  const FlightPlan& plan_;
  GeodeticPosition home_;
  bool relative_;
  bool to_amsl_;
};

inline double roundTo(double value, double scale) { return std::round(value * scale) / scale; }
constexpr double kDegreeScale = 1e8;  // latitude, longitude: 1e-8 deg is about 1 mm
constexpr double kValueScale = 1e4;   // metres, seconds, degrees of heading: 0.1 mm, 1e-4

/// Text as XML character data: & < > escaped.
inline std::string xmlEscaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '&') {
      out += "&amp;";
    } else if (c == '<') {
      out += "&lt;";
    } else if (c == '>') {
      out += "&gt;";
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace flight_plan::detail
