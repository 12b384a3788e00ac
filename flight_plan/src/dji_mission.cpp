#include "flight_plan/dji_mission.hpp"

#include <zip.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "export_common.hpp"
#include "file_formats/atomic_file.hpp"
#include "file_formats/number_text.hpp"

namespace flight_plan {

namespace wpml {

int droneEnumValue(config::DjiAircraft aircraft) { return aircraft == config::DjiAircraft::M350Rtk ? 89 : 60; }

int droneSubEnumValue(config::DjiAircraft) { return 0; }

int payloadEnumValue(config::DjiPayload payload) {
  switch (payload) {
    case config::DjiPayload::ZenmuseL2: return 84;
    case config::DjiPayload::ZenmuseL1: return 51;
    case config::DjiPayload::ZenmuseP1: return 50;
    case config::DjiPayload::H20: return 42;
    case config::DjiPayload::H20T: return 43;
    case config::DjiPayload::H20N: return 61;
  }
  return 84;
}

}  // namespace wpml

namespace {

using detail::kDegreeScale;
using detail::kRadToDeg;
using detail::kValueScale;
using detail::roundTo;
using file_formats::formatNumber;

constexpr double kMaxTransitionalSpeed = 15.0;                // m/s, WPML's globalTransitionalSpeed
constexpr double kMinSecurityHeight = 2.0, kMaxSecurityHeight = 1500.0;  // m, takeOffSecurityHeight
constexpr double kMinGimbalPitch = -90.0, kMaxGimbalPitch = 30.0;        // deg, Zenmuse gimbals

/// A compass heading as WPML wants it: degrees in [-180, 180], 0 north, 90 east.
double wpmlHeading(double enu_yaw) {
  const double h = compassHeadingDeg(enu_yaw);
  return h > 180.0 ? h - 360.0 : h;
}

std::string number(double v, double scale = kValueScale) { return formatNumber(roundTo(v, scale)); }

/// XML built element by element, indented.
class Xml {
 public:
  Xml& open(const std::string& tag) {
    line("<" + tag + ">");
    ++depth_;
    return *this;
  }
  Xml& close(const std::string& tag) {
    --depth_;
    return line("</" + tag + ">");
  }
  Xml& leaf(const std::string& tag, const std::string& value) {
    return line("<" + tag + ">" + detail::xmlEscaped(value) + "</" + tag + ">");
  }
  Xml& leaf(const std::string& tag, int value) { return leaf(tag, std::to_string(value)); }
  Xml& line(const std::string& text) {
    text_ += std::string(2 * depth_, ' ') + text + "\n";
    return *this;
  }
  std::string str() const { return text_; }

 private:
  std::string text_;
  int depth_ = 0;
};

/// A waypoint of the wayline: a route waypoint the vehicle flies to, and the turn in place
/// (the route's waypoints at the same position after it) it makes there.
struct Stop {
  const planning::Waypoint* at = nullptr;
  std::vector<const planning::Waypoint*> turn;  ///< in order; each a heading to rotate to
};

std::vector<Stop> stops(const planning::Route& route) {
  std::vector<Stop> out;
  for (const planning::Waypoint& w : route.waypoints) {
    if (!out.empty() && w.position == out.back().at->position) {
      out.back().turn.push_back(&w);
    } else {
      out.push_back({&w, {}});
    }
  }
  return out;
}

struct Heights {
  double height;     ///< above home, or EGM96
  double execute;    ///< waylines.wpml's: above home, or WGS-84 ellipsoidal
  double ellipsoid;  ///< template.kml's ellipsoidHeight
};

class Writer {
 public:
  Writer(const FlightPlan& plan, const config::ExportOptions& options)
      : plan_(plan), options_(options), place_(plan, options.altitude_frame), stops_(stops(plan.route)) {}

  std::string templateKml() const {
    Xml x;
    header(x);
    x.leaf("wpml:author", "nbv plan");
    missionConfig(x, false);
    x.open("Folder");
    x.leaf("wpml:templateType", "waypoint").leaf("wpml:templateId", 0);
    x.open("wpml:waylineCoordinateSysParam")
        .leaf("wpml:coordinateMode", "WGS84")
        .leaf("wpml:heightMode", relative() ? "relativeToStartPoint" : "EGM96")
        .close("wpml:waylineCoordinateSysParam");
    x.leaf("wpml:autoFlightSpeed", number(plan_.limits.vmax))
        .leaf("wpml:globalWaypointTurnMode", kTurnMode)
        .leaf("wpml:gimbalPitchMode", "manual")  // the NBV's gimbalRotate action sets it
        .leaf("wpml:globalHeight", number(heights(*stops_.front().at).height));
    x.open("wpml:globalWaypointHeadingParam")
        .leaf("wpml:waypointHeadingMode", "followWayline")
        .leaf("wpml:waypointHeadingPathMode", "followBadArc")
        .close("wpml:globalWaypointHeadingParam");
    int group = 0;
    for (std::size_t i = 0; i < stops_.size(); ++i) {
      const Stop& s = stops_[i];
      const Heights h = heights(*s.at);
      x.open("Placemark");
      point(x, *s.at);
      x.leaf("wpml:index", int(i)).leaf("wpml:useGlobalHeight", 0);
      x.leaf("wpml:ellipsoidHeight", number(h.ellipsoid)).leaf("wpml:height", number(h.height));
      x.leaf("wpml:useGlobalSpeed", 0).leaf("wpml:waypointSpeed", number(plan_.limits.vmax));
      x.leaf("wpml:useGlobalHeadingParam", 0);
      headingParam(x, *s.at);
      x.leaf("wpml:useGlobalTurnParam", 0);
      turnParam(x);
      actions(x, s, int(i), group);
      x.close("Placemark");
    }
    x.close("Folder");
    return footer(x);
  }

  std::string waylinesWpml() const {
    Xml x;
    header(x);
    missionConfig(x, true);
    x.open("Folder");
    x.leaf("wpml:templateId", 0)
        .leaf("wpml:executeHeightMode", relative() ? "relativeToStartPoint" : "WGS84")
        .leaf("wpml:waylineId", 0)
        .leaf("wpml:autoFlightSpeed", number(plan_.limits.vmax));
    int group = 0;
    for (std::size_t i = 0; i < stops_.size(); ++i) {
      const Stop& s = stops_[i];
      x.open("Placemark");
      point(x, *s.at);
      x.leaf("wpml:index", int(i))
          .leaf("wpml:executeHeight", number(heights(*s.at).execute))
          .leaf("wpml:waypointSpeed", number(plan_.limits.vmax));
      headingParam(x, *s.at);
      turnParam(x);
      actions(x, s, int(i), group);
      x.close("Placemark");
    }
    x.close("Folder");
    return footer(x);
  }

 private:
  static constexpr const char* kTurnMode = "toPointAndStopWithDiscontinuityCurvature";

  bool relative() const { return options_.altitude_frame == config::AltitudeFrame::RelativeToHome; }

  Heights heights(const planning::Waypoint& w) const {
    const GeodeticPosition g = place_.place(w.position);
    if (relative()) return {g.alt, g.alt, g.alt};  // as DJI Pilot 2 writes a relative mission
    const double ellipsoid = g.alt + egm96Undulation(g.lat, g.lon);
    return {g.alt, ellipsoid, ellipsoid};
  }

  static void header(Xml& x) {
    x.line("<?xml version=\"1.0\" encoding=\"UTF-8\"?>");
    x.line(std::string("<kml xmlns=\"http://www.opengis.net/kml/2.2\" xmlns:wpml=\"") + wpml::kNamespace + "\">");
    x.open("Document");
  }
  static std::string footer(Xml& x) {
    x.close("Document");
    x.line("</kml>");
    return x.str();
  }

  void missionConfig(Xml& x, bool waylines) const {
    const double start_height = place_.heightAboveHome(plan_.route.waypoints.front().position);
    double highest = start_height;
    for (const planning::Waypoint& w : plan_.route.waypoints) highest = std::max(highest, place_.heightAboveHome(w.position));
    x.open("wpml:missionConfig")
        .leaf("wpml:flyToWaylineMode", "safely")
        .leaf("wpml:finishAction", options_.end == config::MissionEnd::Land ? "autoLand" : "goHome")
        .leaf("wpml:exitOnRCLost", "executeLostAction")
        .leaf("wpml:executeRCLostAction", "goBack")
        .leaf("wpml:takeOffSecurityHeight", number(std::clamp(start_height, kMinSecurityHeight, kMaxSecurityHeight)))
        .leaf("wpml:globalTransitionalSpeed", number(std::min(plan_.limits.vmax, kMaxTransitionalSpeed)));
    if (waylines) x.leaf("wpml:globalRTHHeight", number(highest));
    x.open("wpml:droneInfo")
        .leaf("wpml:droneEnumValue", wpml::droneEnumValue(options_.dji_aircraft))
        .leaf("wpml:droneSubEnumValue", wpml::droneSubEnumValue(options_.dji_aircraft))
        .close("wpml:droneInfo");
    x.open("wpml:payloadInfo")
        .leaf("wpml:payloadEnumValue", wpml::payloadEnumValue(options_.dji_payload))
        .leaf("wpml:payloadSubEnumValue", 0)
        .leaf("wpml:payloadPositionIndex", 0)
        .close("wpml:payloadInfo");
    x.close("wpml:missionConfig");
  }

  void point(Xml& x, const planning::Waypoint& w) const {
    const GeodeticPosition g = place_.place(w.position);
    x.open("Point").leaf("coordinates", number(g.lon, kDegreeScale) + "," + number(g.lat, kDegreeScale)).close("Point");
  }

  static void headingParam(Xml& x, const planning::Waypoint& w) {
    x.open("wpml:waypointHeadingParam")
        .leaf("wpml:waypointHeadingMode", "smoothTransition")
        .leaf("wpml:waypointHeadingAngle", int(std::lround(wpmlHeading(w.yaw))))
        .leaf("wpml:waypointHeadingPathMode", "followBadArc")
        .close("wpml:waypointHeadingParam");
  }

  static void turnParam(Xml& x) {
    x.open("wpml:waypointTurnParam")
        .leaf("wpml:waypointTurnMode", kTurnMode)
        .leaf("wpml:waypointTurnDampingDist", 0)
        .close("wpml:waypointTurnParam");
  }

  /// The gimbal's pitch toward the NBV's gap, deg (down negative), within the gimbal's range.
  std::optional<double> gimbalPitch(const planning::Waypoint& w) const {
    if (!w.nbv_rank) return std::nullopt;
    const auto gap = plan_.gaps.find(*w.nbv_rank);
    if (gap == plan_.gaps.end()) return std::nullopt;
    const Eigen::Vector3d d = gap->second - w.position;
    return std::clamp(std::atan2(d.z(), d.head<2>().norm()) * kRadToDeg, kMinGimbalPitch, kMaxGimbalPitch);
  }

  void actions(Xml& x, const Stop& s, int index, int& group) const {
    const std::optional<double> pitch = gimbalPitch(*s.at);
    const double hold = s.at->nbv_rank ? options_.nbv_hold_s : 0.0;
    if (!pitch && hold <= 0.0 && s.turn.empty()) return;
    x.open("wpml:actionGroup")
        .leaf("wpml:actionGroupId", group++)
        .leaf("wpml:actionGroupStartIndex", index)
        .leaf("wpml:actionGroupEndIndex", index)
        .leaf("wpml:actionGroupMode", "sequence");
    x.open("wpml:actionTrigger").leaf("wpml:actionTriggerType", "reachPoint").close("wpml:actionTrigger");
    int id = 0;
    if (pitch) {
      action(x, id, "gimbalRotate")
          .leaf("wpml:gimbalHeadingYawBase", "north")
          .leaf("wpml:gimbalRotateMode", "absoluteAngle")
          .leaf("wpml:gimbalPitchRotateEnable", 1)
          .leaf("wpml:gimbalPitchRotateAngle", number(*pitch))
          .leaf("wpml:gimbalRollRotateEnable", 0)
          .leaf("wpml:gimbalRollRotateAngle", 0)
          .leaf("wpml:gimbalYawRotateEnable", 0)
          .leaf("wpml:gimbalYawRotateAngle", 0)
          .leaf("wpml:gimbalRotateTimeEnable", 0)
          .leaf("wpml:gimbalRotateTime", 0)
          .leaf("wpml:payloadPositionIndex", 0);
      endAction(x);
    }
    if (hold > 0.0) {
      action(x, id, "hover").leaf("wpml:hoverTime", number(hold));
      endAction(x);
    }
    double yaw = s.at->yaw;
    for (const planning::Waypoint* w : s.turn) {
      const double turn = std::remainder(w->yaw - yaw, 2.0 * M_PI);
      yaw = w->yaw;
      // ENU yaw grows counter-clockwise seen from above.
      action(x, id, "rotateYaw")
          .leaf("wpml:aircraftHeading", number(wpmlHeading(w->yaw)))
          .leaf("wpml:aircraftPathMode", turn > 0.0 ? "counterClockwise" : "clockwise");
      endAction(x);
    }
    x.close("wpml:actionGroup");
  }

  static Xml& action(Xml& x, int& id, const char* func) {
    x.open("wpml:action").leaf("wpml:actionId", id++).leaf("wpml:actionActuatorFunc", func);
    return x.open("wpml:actionActuatorFuncParam");
  }
  static void endAction(Xml& x) { x.close("wpml:actionActuatorFuncParam").close("wpml:action"); }

  const FlightPlan& plan_;
  const config::ExportOptions& options_;
  detail::Placement place_;
  std::vector<Stop> stops_;
};

}  // namespace

WpmlDocuments wpmlDocuments(const FlightPlan& plan, const config::ExportOptions& options) {
  detail::validate(plan, options);
  const Writer writer(plan, options);
  return {writer.templateKml(), writer.waylinesWpml()};
}

void writeDjiKmz(const std::filesystem::path& path, const FlightPlan& plan, const config::ExportOptions& options) {
  const WpmlDocuments docs = wpmlDocuments(plan, options);
  file_formats::writeFileAtomicallyByName(path, [&](const std::filesystem::path& tmp) {
    int code = 0;
    zip_t* zip = zip_open(tmp.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &code);
    if (!zip) {
      zip_error_t error;
      zip_error_init_with_code(&error, code);
      const std::string what = zip_error_strerror(&error);
      zip_error_fini(&error);
      throw std::runtime_error(path.string() + ": libzip cannot create it: " + what);
    }
    for (const auto& [name, text] : {std::pair{wpml::kTemplateEntry, &docs.template_kml},
                                     std::pair{wpml::kWaylinesEntry, &docs.waylines_wpml}}) {
      zip_source_t* source = zip_source_buffer(zip, text->data(), text->size(), 0);
      if (!source || zip_file_add(zip, name, source, ZIP_FL_ENC_UTF_8) < 0) {
        const std::string what = zip_strerror(zip);
        if (source) zip_source_free(source);
        zip_discard(zip);
        throw std::runtime_error(path.string() + ": libzip cannot add " + name + ": " + what);
      }
    }
    if (zip_close(zip) != 0) {
      const std::string what = zip_strerror(zip);
      zip_discard(zip);
      throw std::runtime_error(path.string() + ": libzip cannot write it: " + what);
    }
  });
}

}  // namespace flight_plan
