#include "flight_plan/flight_export.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>

#include "file_formats/atomic_file.hpp"
#include "file_formats/number_text.hpp"
#include "export_common.hpp"
#include "flight_plan/dji_mission.hpp"

namespace flight_plan {

namespace {

using file_formats::formatNumber;
using file_formats::parseNumber;
using detail::kDegreeScale;
using detail::kRadToDeg;
using detail::kValueScale;
using detail::Placement;
using detail::requirePositive;
using detail::roundTo;
using detail::validate;
using detail::xmlEscaped;

/// Rounds to what a flight controller can use, so the files read well (MISSION_ITEM_INT
/// carries 1e-7 deg): latitude and longitude to 1e-8 deg, the other values to 1e-4.
MissionItem rounded(MissionItem item) {
  for (std::size_t p = 0; p < item.params.size(); ++p) {
    item.params[p] = roundTo(item.params[p], (p == 4 || p == 5) ? kDegreeScale : kValueScale);
  }
  return item;
}

/// The geofence box's footprint at its floor, clockwise seen from above: SW, NW, NE, SE.
std::array<GeodeticPosition, 4> fenceCorners(const FlightPlan& plan) {
  const Eigen::AlignedBox3d& box = plan.geofence;
  const double x[] = {box.min().x(), box.min().x(), box.max().x(), box.max().x()};
  const double y[] = {box.min().y(), box.max().y(), box.max().y(), box.min().y()};
  std::array<GeodeticPosition, 4> corners;
  for (std::size_t i = 0; i < 4; ++i) {
    corners[i] = plan.frame.toGeodetic({x[i], y[i], box.min().z()});
    corners[i].lat = roundTo(corners[i].lat, kDegreeScale);
    corners[i].lon = roundTo(corners[i].lon, kDegreeScale);
  }
  return corners;
}

MissionItem commandItem(int command, std::array<double, 4> p) {
  return MissionItem{command, mav::kFrameMission, {p[0], p[1], p[2], p[3], 0.0, 0.0, 0.0}, true};
}

}  // namespace

std::vector<MissionItem> missionItems(const FlightPlan& plan, const config::ExportOptions& options) {
  validate(plan, options);
  const Placement place(plan, options.altitude_frame);
  const auto& waypoints = plan.route.waypoints;
  const double first_heading = compassHeadingDeg(waypoints.front().yaw);

  std::vector<MissionItem> items;
  // Straight up above home to the start's height: the route begins where take-off ends.
  GeodeticPosition takeoff = place.home();
  takeoff.alt = place.place(waypoints.front().position).alt;
  items.push_back(place.item(mav::kCmdNavTakeoff, takeoff, {0.0, 0.0, 0.0, first_heading}));
  // Ground speed (type 1) of the route's timing, throttle unchanged (-1).
  items.push_back(commandItem(mav::kCmdDoChangeSpeed, {1.0, plan.limits.vmax, -1.0, 0.0}));

  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    const planning::Waypoint& w = waypoints[i];
    const double heading = compassHeadingDeg(w.yaw);
    // A waypoint where the one before is a turn in place (the NBV's sweep, or a hover until
    // facing the gap): flown as a waypoint there, held for the turn's time.
    const bool in_place = i > 0 && w.position == waypoints[i - 1].position;
    const double turn = in_place ? std::remainder(w.yaw - waypoints[i - 1].yaw, 2.0 * M_PI) : 0.0;
    if (options.autopilot == config::Autopilot::ArduPilot) {
      // ArduPilot ignores a waypoint's yaw: CONDITION_YAW (absolute heading, param4 0) starts
      // as the waypoint before completes and runs during this one (its verify keeps the fixed
      // yaw against the waypoint's own). Direction (param3): the turn's, -1 counter-clockwise
      // (ENU yaw growing), 1 clockwise; 0 (shortest) for the turn toward a course.
      const double direction = turn > 0.0 ? -1.0 : turn < 0.0 ? 1.0 : 0.0;
      items.push_back(commandItem(mav::kCmdConditionYaw,
                                  {heading, plan.limits.yaw_rate * kRadToDeg, direction, 0.0}));
    }
    const double hold = (w.nbv_rank ? options.nbv_hold_s : 0.0) + (in_place ? w.t - waypoints[i - 1].t : 0.0);
    items.push_back(place.item(mav::kCmdNavWaypoint, place.place(w.position),
                               {hold, options.acceptance_radius, 0.0, heading}));
  }

  if (options.end == config::MissionEnd::ReturnToLaunch) {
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
                  const config::ExportOptions& options) {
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

  // QGroundControl wants the fence polygon wound clockwise, as fenceCorners() gives it.
  json polygon = json::array();
  for (const GeodeticPosition& corner : fenceCorners(plan))
    polygon.push_back({corner.lat, corner.lon});

  const json doc = {
      {"fileType", "Plan"},
      {"version", 1},
      {"groundStation", "QGroundControl"},
      {"mission",
       {{"version", 2},
        {"firmwareType",
         options.autopilot == config::Autopilot::PX4 ? mav::kAutopilotPx4 : mav::kAutopilotArduPilot},
        {"vehicleType", mav::kTypeQuadrotor},
        {"cruiseSpeed", plan.limits.vmax},
        {"hoverSpeed", plan.limits.vmax},
        {"plannedHomePosition", {home_item.params[4], home_item.params[5], home_item.params[6]}},
        {"items", jitems}}},
      {"geoFence",
       {{"version", 2},
        {"circles", json::array()},
        {"polygons", json::array({{{"inclusion", true}, {"polygon", polygon}, {"version", 1}}})}}},
      {"rallyPoints", {{"version", 2}, {"points", json::array()}}},
  };
  file_formats::writeFileAtomically(path, doc.dump(4) + "\n");
}

void writeWaypointList(const std::filesystem::path& path, const FlightPlan& plan,
                       const config::ExportOptions& options) {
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
  file_formats::writeFileAtomically(path, text);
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
    const std::vector<std::string_view> f = file_formats::splitFields(line, '\t');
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

// ---- map viewers ------------------------------------------------------------------------------

namespace {

/// "lon,lat,alt" as KML writes a position.
std::string kmlPosition(const GeodeticPosition& g) {
  return formatNumber(roundTo(g.lon, kDegreeScale)) + "," +
         formatNumber(roundTo(g.lat, kDegreeScale)) + "," +
         formatNumber(roundTo(g.alt, kValueScale));
}

std::string kmlPlacemark(const std::string& name, const std::string& description,
                         const std::string& style, const std::string& geometry) {
  return "    <Placemark>\n      <name>" + name + "</name>\n      <description>" + description +
         "</description>\n      <styleUrl>#" + style + "</styleUrl>\n      " + geometry +
         "\n    </Placemark>\n";
}

nlohmann::json geoJsonPosition(const GeodeticPosition& g) {
  return {roundTo(g.lon, kDegreeScale), roundTo(g.lat, kDegreeScale), roundTo(g.alt, kValueScale)};
}

nlohmann::json geoJsonFeature(nlohmann::json geometry, nlohmann::json properties) {
  return {{"type", "Feature"},
          {"geometry", std::move(geometry)},
          {"properties", std::move(properties)}};
}

std::string nbvDescription(const planning::Waypoint& w) {
  return "NBV " + std::to_string(*w.nbv_rank) + ": heading " +
         formatNumber(roundTo(compassHeadingDeg(w.yaw), 10.0)) +
         " deg, reached at t = " + formatNumber(roundTo(w.t, 10.0)) + " s";
}

}  // namespace

void writeKml(const std::filesystem::path& path, const FlightPlan& plan,
              const config::ExportOptions& options) {
  validate(plan, options);
  const Placement place(plan, options.altitude_frame);
  const std::string mode = place.relative() ? "relativeToGround" : "absolute";
  const std::string mode_text =
      place.relative() ? "Altitudes are heights above home (altitudeMode relativeToGround: "
                         "the ground is taken as level with home)."
                       : "Altitudes are absolute (altitudeMode absolute), above mean sea level "
                         "(EGM96).";
  auto point = [&](const Eigen::Vector3d& enu) {
    return "<Point><altitudeMode>" + mode + "</altitudeMode><coordinates>" +
           kmlPosition(place.place(enu)) + "</coordinates></Point>";
  };

  std::string route;
  for (const planning::Waypoint& w : plan.route.waypoints) {
    route += (route.empty() ? "" : " ") + kmlPosition(place.place(w.position));
  }
  std::string fence;
  const auto corners = fenceCorners(plan);
  for (std::size_t i = 0; i <= corners.size(); ++i) {  // a KML ring repeats its first vertex
    GeodeticPosition c = corners[i % corners.size()];
    c.alt = 0.0;
    fence += (i == 0 ? "" : " ") + kmlPosition(c);
  }

  std::string kml =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n  <Document>\n"
      "    <name>nbv mission</name>\n    <description>" +
      mode_text + " " + xmlEscaped(plan.frame_note) + " Flight time " + formatNumber(roundTo(plan.route.flight_time_s, 10.0)) +
      " s, path length " + formatNumber(roundTo(plan.route.length_m, 10.0)) +
      " m.</description>\n"
      "    <Style "
      "id=\"route\"><LineStyle><color>ff00a5ff</color><width>3</width></LineStyle></Style>\n"
      "    <Style id=\"nbv\"><IconStyle><color>ff0000ff</color></IconStyle></Style>\n"
      "    <Style id=\"home\"><IconStyle><color>ff00ff00</color></IconStyle></Style>\n"
      "    <Style id=\"fence\"><LineStyle><color>ff0000ff</color><width>2</width></LineStyle>"
      "<PolyStyle><color>330000ff</color></PolyStyle></Style>\n";
  kml += kmlPlacemark("route", mode_text, "route",
                      "<LineString><altitudeMode>" + mode + "</altitudeMode><coordinates>" + route +
                          "</coordinates></LineString>");
  for (const planning::Waypoint& w : plan.route.waypoints) {
    if (w.nbv_rank) {
      kml += kmlPlacemark("NBV " + std::to_string(*w.nbv_rank), nbvDescription(w), "nbv",
                          point(w.position));
    }
  }
  kml += kmlPlacemark("home", "take-off and landing", "home", point(plan.home));
  kml += kmlPlacemark("geofence", "the mapping box: inclusion fence", "fence",
                      "<Polygon><altitudeMode>clampToGround</altitudeMode><outerBoundaryIs>"
                      "<LinearRing><coordinates>" +
                          fence + "</coordinates></LinearRing></outerBoundaryIs></Polygon>");
  kml += "  </Document>\n</kml>\n";
  file_formats::writeFileAtomically(path, kml);
}

void writeGeoJson(const std::filesystem::path& path, const FlightPlan& plan,
                  const config::ExportOptions& options) {
  using nlohmann::json;
  validate(plan, options);
  // RFC 7946 wants absolute heights: those of the frame's datum, which the document names.
  const Placement place(plan, config::AltitudeFrame::Absolute, /*to_amsl=*/false);

  json features = json::array();
  json line = json::array();
  for (const planning::Waypoint& w : plan.route.waypoints) {
    line.push_back(geoJsonPosition(place.place(w.position)));
  }
  features.push_back(geoJsonFeature({{"type", "LineString"}, {"coordinates", line}},
                                    {{"name", "route"},
                                     {"flight_time_s", plan.route.flight_time_s},
                                     {"length_m", plan.route.length_m}}));
  for (const planning::Waypoint& w : plan.route.waypoints) {
    if (!w.nbv_rank) continue;
    features.push_back(geoJsonFeature(
        {{"type", "Point"}, {"coordinates", geoJsonPosition(place.place(w.position))}},
        {{"name", "NBV " + std::to_string(*w.nbv_rank)},
         {"rank", *w.nbv_rank},
         {"heading_deg", roundTo(compassHeadingDeg(w.yaw), kValueScale)},
         {"t_s", w.t},
         {"height_above_home_m", roundTo(place.heightAboveHome(w.position), kValueScale)}}));
  }
  features.push_back(
      geoJsonFeature({{"type", "Point"}, {"coordinates", geoJsonPosition(place.place(plan.home))}},
                     {{"name", "home"}, {"height_above_home_m", 0.0}}));
  // RFC 7946 winds exterior rings counter-clockwise and closes them.
  json ring = json::array();
  const auto corners = fenceCorners(plan);
  for (std::size_t i = 0; i <= corners.size(); ++i) {
    const GeodeticPosition& c = corners[(corners.size() - i) % corners.size()];
    ring.push_back({c.lon, c.lat});
  }
  features.push_back(geoJsonFeature({{"type", "Polygon"}, {"coordinates", json::array({ring})}},
                                    {{"name", "geofence"}, {"inclusion", true}}));
  json doc = {{"type", "FeatureCollection"}, {"features", features}};
  doc["nbv_frame"] = {{"note", plan.frame_note},  // a foreign member (RFC 7946, 6.1)
                      {"altitude_datum", plan.heights ? plan.heights->name() : "the --origin altitude's"}};
  file_formats::writeFileAtomically(path, doc.dump(2) + "\n");
}

void writeFlightExports(const std::filesystem::path& folder, const FlightPlan& plan,
                        const config::ExportOptions& options) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw std::runtime_error("cannot create folder " + folder.string() + ": " + ec.message());
  writeQgcPlan(folder / kQgcPlanFile, plan, options);
  writeWaypointList(folder / kWaypointListFile, plan, options);
  writeKml(folder / kKmlFile, plan, options);
  writeGeoJson(folder / kGeoJsonFile, plan, options);
  writeDjiKmz(folder / kDjiKmzFile, plan, options);
}

// ---- checks -----------------------------------------------------------------------------------

namespace {

std::string describePosition(const Eigen::Vector3d& p) {
  return "(" + formatNumber(roundTo(p.x(), 100.0)) + ", " + formatNumber(roundTo(p.y(), 100.0)) +
         ", " + formatNumber(roundTo(p.z(), 100.0)) + ") m";
}

std::string describeBox(const Eigen::AlignedBox3d& box) {
  return describePosition(box.min()) + " .. " + describePosition(box.max());
}

}  // namespace

std::vector<Violation> checkFlightPlan(const FlightPlan& plan, const config::ExportOptions& options,
                                       double flight_time_budget_s) {
  validate(plan, options);
  requirePositive(flight_time_budget_s, "flight_time_budget_s");

  const Placement place(plan, config::AltitudeFrame::RelativeToHome);
  std::vector<Violation> found;
  const auto& waypoints = plan.route.waypoints;
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    const Eigen::Vector3d& p = waypoints[i].position;
    const std::string name = "waypoint " + std::to_string(i) + " at " + describePosition(p);
    if (!plan.geofence.contains(p)) {
      found.push_back({Violation::Kind::OutsideGeofence, i,
                       name + " is outside the geofence box " + describeBox(plan.geofence)});
    }
    const double height = place.heightAboveHome(p);
    if (height < options.min_altitude_m) {
      found.push_back({Violation::Kind::BelowMinAltitude, i,
                       name + " is " + formatNumber(roundTo(height, 100.0)) +
                           " m above home, below the minimum " +
                           formatNumber(options.min_altitude_m) + " m"});
    } else if (height > options.max_altitude_m) {
      found.push_back({Violation::Kind::AboveMaxAltitude, i,
                       name + " is " + formatNumber(roundTo(height, 100.0)) +
                           " m above home, above the maximum " +
                           formatNumber(options.max_altitude_m) + " m"});
    }
  }
  const Eigen::Vector2d home_xy = plan.home.head<2>();
  if ((home_xy.array() < plan.geofence.min().head<2>().array()).any() ||
      (home_xy.array() > plan.geofence.max().head<2>().array()).any()) {
    found.push_back({Violation::Kind::HomeOutsideGeofence, std::nullopt,
                     "home " + describePosition(plan.home) +
                         " is outside the geofence's footprint " + describeBox(plan.geofence)});
  }
  std::size_t holds = 0;
  for (const planning::Waypoint& w : waypoints) holds += w.nbv_rank ? 1 : 0;
  const double time = plan.route.flight_time_s + static_cast<double>(holds) * options.nbv_hold_s;
  if (time > flight_time_budget_s) {
    found.push_back({Violation::Kind::OverBudget, std::nullopt,
                     "flight time " + formatNumber(roundTo(time, 10.0)) + " s (route " +
                         formatNumber(roundTo(plan.route.flight_time_s, 10.0)) + " s + " +
                         std::to_string(holds) + " NBV holds of " +
                         formatNumber(options.nbv_hold_s) + " s) exceeds the budget of " +
                         formatNumber(flight_time_budget_s) + " s"});
  }
  return found;
}

void requireFlyable(const FlightPlan& plan, const config::ExportOptions& options,
                    double flight_time_budget_s) {
  const std::vector<Violation> found = checkFlightPlan(plan, options, flight_time_budget_s);
  if (found.empty()) return;
  std::string message = "the route must not be flown as planned:";
  for (const Violation& v : found) message += "\n  - " + v.message;
  throw std::invalid_argument(message);
}

}  // namespace flight_plan
