#include "mission/flight_export.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>

#include "mission/atomic_file.hpp"
#include "number_text.hpp"

namespace mission {

namespace {

using detail::formatNumber;
using detail::parseNumber;

constexpr double kRadToDeg = 180.0 / M_PI;

void requireFinite(const Eigen::Vector3d& v, const std::string& what) {
  if (!v.allFinite()) throw std::invalid_argument("flight export: " + what + " is not finite");
}

void requirePositive(double value, const char* name, bool zero_allowed = false) {
  if (!std::isfinite(value) || value < 0.0 || (!zero_allowed && value == 0.0)) {
    throw std::invalid_argument(std::string("flight export: ") + name + " must be " +
                                (zero_allowed ? ">= 0" : "> 0") + ", got " + formatNumber(value));
  }
}

void validate(const FlightPlan& plan, const ExportOptions& options) {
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
  requirePositive(options.cruise_speed, "cruise_speed");
  requirePositive(options.acceptance_radius, "acceptance_radius");
  requirePositive(options.nbv_hold_s, "nbv_hold_s", /*zero_allowed=*/true);
  requirePositive(options.yaw_rate, "yaw_rate");
}

/// Places ENU positions on the earth with the altitudes of the chosen frame.
class Placement {
 public:
  Placement(const FlightPlan& plan, AltitudeFrame frame)
      : plan_(plan),
        home_(plan.frame.toGeodetic(plan.home)),
        relative_(frame == AltitudeFrame::RelativeToHome) {}

  int mavFrame() const { return relative_ ? mav::kFrameGlobalRelativeAlt : mav::kFrameGlobal; }
  const GeodeticPosition& home() const { return home_; }

  /// The position in the export's frame: latitude, longitude, altitude.
  GeodeticPosition place(const Eigen::Vector3d& enu) const {
    GeodeticPosition g = plan_.frame.toGeodetic(enu);
    if (relative_) g.alt -= home_.alt;
    return g;
  }

  /// An item at a position: params 5..7 from `at`, 1..4 given.
  MissionItem item(int command, const GeodeticPosition& at, std::array<double, 4> p) const {
    return MissionItem{command, mavFrame(), {p[0], p[1], p[2], p[3], at.lat, at.lon, at.alt}, true};
  }

 private:
  const FlightPlan& plan_;
  GeodeticPosition home_;
  bool relative_;
};

/// Rounds to what a flight controller can use, so the files read well: latitude and longitude
/// to 1e-8 deg (1 mm; MISSION_ITEM_INT carries 1e-7), the other values to 0.1 mm or 1e-4 deg.
double roundTo(double value, double scale) { return std::round(value * scale) / scale; }
constexpr double kDegreeScale = 1e8;
constexpr double kValueScale = 1e4;

MissionItem rounded(MissionItem item) {
  for (std::size_t p = 0; p < item.params.size(); ++p) {
    item.params[p] = roundTo(item.params[p], (p == 4 || p == 5) ? kDegreeScale : kValueScale);
  }
  return item;
}

MissionItem commandItem(int command, std::array<double, 4> p) {
  return MissionItem{command, mav::kFrameMission, {p[0], p[1], p[2], p[3], 0.0, 0.0, 0.0}, true};
}

}  // namespace

std::vector<MissionItem> missionItems(const FlightPlan& plan, const ExportOptions& options) {
  validate(plan, options);
  const Placement place(plan, options.altitude_frame);
  const auto& waypoints = plan.route.waypoints;
  const double first_heading = compassHeadingDeg(waypoints.front().yaw);

  std::vector<MissionItem> items;
  // Straight up above home to the start's height: the route begins where take-off ends.
  GeodeticPosition takeoff = place.home();
  takeoff.alt = place.place(waypoints.front().position).alt;
  items.push_back(place.item(mav::kCmdNavTakeoff, takeoff, {0.0, 0.0, 0.0, first_heading}));
  // Ground speed (type 1), throttle unchanged (-1): the speed the route was timed for.
  items.push_back(commandItem(mav::kCmdDoChangeSpeed, {1.0, options.cruise_speed, -1.0, 0.0}));

  for (const planning::Waypoint& w : waypoints) {
    const double heading = compassHeadingDeg(w.yaw);
    if (options.autopilot == Autopilot::ArduPilot) {
      // Runs while flying to the next waypoint: absolute heading (param4 0), shortest turn.
      items.push_back(
          commandItem(mav::kCmdConditionYaw, {heading, options.yaw_rate * kRadToDeg, 0.0, 0.0}));
    }
    const double hold = w.nbv_rank ? options.nbv_hold_s : 0.0;
    items.push_back(place.item(mav::kCmdNavWaypoint, place.place(w.position),
                               {hold, options.acceptance_radius, 0.0, heading}));
  }

  if (options.end == MissionEnd::ReturnToLaunch) {
    items.push_back(commandItem(mav::kCmdNavReturnToLaunch, {0.0, 0.0, 0.0, 0.0}));
  } else {
    const GeodeticPosition touchdown = place.place(plan.home);
    const double last_heading = compassHeadingDeg(waypoints.back().yaw);
    items.push_back(place.item(mav::kCmdNavLand, touchdown, {0.0, 0.0, 0.0, last_heading}));
  }
  for (MissionItem& item : items) item = rounded(item);
  return items;
}

MissionItem homeItem(const FlightPlan& plan) {
  const GeodeticPosition home = plan.frame.toGeodetic(plan.home);
  return rounded(MissionItem{mav::kCmdNavWaypoint,
                             mav::kFrameGlobal,
                             {0.0, 0.0, 0.0, 0.0, home.lat, home.lon, home.alt},
                             true});
}

void writeQgcPlan(const std::filesystem::path& path, const FlightPlan& plan,
                  const ExportOptions& options) {
  using nlohmann::json;
  const std::vector<MissionItem> items = missionItems(plan, options);
  const MissionItem home_item = homeItem(plan);

  json jitems = json::array();
  for (std::size_t i = 0; i < items.size(); ++i) {
    jitems.push_back({{"autoContinue", items[i].autocontinue},
                      {"command", items[i].command},
                      {"doJumpId", static_cast<int>(i) + 1},  // QGC numbers them from 1
                      {"frame", items[i].frame},
                      {"params", items[i].params},
                      {"type", "SimpleItem"}});
  }

  // The fence polygon must wind clockwise seen from above: SW, NW, NE, SE.
  const Eigen::AlignedBox3d& box = plan.geofence;
  json polygon = json::array();
  const std::array<std::pair<double, double>, 4> corners = {{{box.min().x(), box.min().y()},
                                                             {box.min().x(), box.max().y()},
                                                             {box.max().x(), box.max().y()},
                                                             {box.max().x(), box.min().y()}}};
  for (const auto& [x, y] : corners) {
    const GeodeticPosition corner = plan.frame.toGeodetic({x, y, box.min().z()});
    polygon.push_back({roundTo(corner.lat, kDegreeScale), roundTo(corner.lon, kDegreeScale)});
  }

  const json doc = {
      {"fileType", "Plan"},
      {"version", 1},
      {"groundStation", "QGroundControl"},
      {"mission",
       {{"version", 2},
        {"firmwareType",
         options.autopilot == Autopilot::PX4 ? mav::kAutopilotPx4 : mav::kAutopilotArduPilot},
        {"vehicleType", mav::kTypeQuadrotor},
        {"cruiseSpeed", options.cruise_speed},
        {"hoverSpeed", options.cruise_speed},
        {"plannedHomePosition", {home_item.params[4], home_item.params[5], home_item.params[6]}},
        {"items", jitems}}},
      {"geoFence",
       {{"version", 2},
        {"circles", json::array()},
        {"polygons", json::array({{{"inclusion", true}, {"polygon", polygon}, {"version", 1}}})}}},
      {"rallyPoints", {{"version", 2}, {"points", json::array()}}},
  };
  writeFileAtomically(path, doc.dump(4) + "\n");
}

void writeWaypointList(const std::filesystem::path& path, const FlightPlan& plan,
                       const ExportOptions& options) {
  std::vector<MissionItem> items = missionItems(plan, options);
  items.insert(items.begin(), homeItem(plan));
  std::string text = "QGC WPL 110\n";
  for (std::size_t i = 0; i < items.size(); ++i) {
    const MissionItem& item = items[i];
    text += std::to_string(i) + '\t' + (i == 0 ? "1" : "0") + '\t' + std::to_string(item.frame) +
            '\t' + std::to_string(item.command);
    for (double p : item.params) text += '\t' + formatNumber(p);
    text += std::string("\t") + (item.autocontinue ? "1" : "0") + '\n';
  }
  writeFileAtomically(path, text);
}

std::vector<MissionItem> readWaypointList(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read waypoint list " + path.string());
  auto fail = [&](int line_no, const std::string& what) {
    return std::runtime_error(path.string() + ":" + std::to_string(line_no) + ": " + what);
  };

  std::string line;
  int line_no = 1;
  auto strip = [&line] {
    if (!line.empty() && line.back() == '\r') line.pop_back();
  };
  if (!std::getline(in, line)) throw fail(1, "empty file, expected \"QGC WPL 110\"");
  strip();
  if (line != "QGC WPL 110") throw fail(1, "expected \"QGC WPL 110\", got \"" + line + "\"");

  std::vector<MissionItem> items;
  while (std::getline(in, line)) {
    ++line_no;
    strip();
    if (line.empty()) continue;
    const std::vector<std::string_view> f = detail::splitFields(line, '\t');
    if (f.size() != 12) {
      throw fail(line_no, "expected 12 tab-separated fields, got " + std::to_string(f.size()));
    }
    int index = 0, current = 0, autocontinue = 0;
    MissionItem item;
    bool ok = parseNumber(f[0], index) && parseNumber(f[1], current) &&
              parseNumber(f[2], item.frame) && parseNumber(f[3], item.command) &&
              parseNumber(f[11], autocontinue);
    for (std::size_t p = 0; p < 7; ++p) ok = ok && parseNumber(f[4 + p], item.params[p]);
    if (!ok) throw fail(line_no, "a field is not a number");
    if (index != static_cast<int>(items.size())) {
      throw fail(line_no, "item index " + std::to_string(index) + ", expected " +
                              std::to_string(items.size()));
    }
    if ((current != 0 && current != 1) || (autocontinue != 0 && autocontinue != 1)) {
      throw fail(line_no, "current and autocontinue must be 0 or 1");
    }
    item.autocontinue = autocontinue == 1;
    items.push_back(item);
  }
  if (items.empty()) throw fail(line_no, "no mission items (not even home)");
  return items;
}

}  // namespace mission
