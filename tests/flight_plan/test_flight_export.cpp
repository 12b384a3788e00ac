#include <gtest/gtest.h>
#include <libxml/parser.h>
#include <libxml/tree.h>
#include <zip.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>

#include "flight_plan/dji_mission.hpp"
#include "flight_plan/flight_export.hpp"
#include "planning/trajectory.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const flight_plan::GeodeticOrigin kOrigin{47.397742, 8.545594, 488.0};

planning::Waypoint waypoint(double x, double y, double z, double yaw, double t,
                            std::optional<int> rank = std::nullopt) {
  return planning::Waypoint{Eigen::Vector3d(x, y, z), yaw, t, rank};
}

/// A route around a 100 m box: start above home, two NBVs, back above home.
flight_plan::FlightPlan examplePlan() {
  planning::Route route;
  route.waypoints = {waypoint(0, 0, 10, 0.0, 0.0), waypoint(30, 20, 15, M_PI / 2, 20.0, 1),
                     waypoint(-25, 40, 25, M_PI, 50.0, 2), waypoint(0, 0, 10, -M_PI / 2, 80.0)};
  route.flight_time_s = 80.0;
  route.length_m = 150.0;
  planning::FlightLimits limits;
  limits.vmax = 3.0;
  limits.yaw_rate = 0.5;
  return flight_plan::FlightPlan{
      route, Eigen::AlignedBox3d(Eigen::Vector3d(-50, -50, 0), Eigen::Vector3d(50, 50, 40)),
      Eigen::Vector3d(0, 0, 0), flight_plan::LocalFrame(kOrigin), limits, nullptr, "", {}};
}

/// Options for absolute altitudes and a landing at home.
config::ExportOptions absoluteLanding() {
  config::ExportOptions options;
  options.altitude_frame = config::AltitudeFrame::Absolute;
  options.end = config::MissionEnd::Land;
  return options;
}

class FlightExport : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("nbv_export_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  json readJson(const fs::path& file) const {
    std::ifstream in(file);
    return json::parse(in);
  }
  std::string readText(const fs::path& file) const {
    std::ifstream in(file);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  fs::path dir_;
};

/// The signed area of a lat/lon ring in the (east = lon, north = lat) plane: < 0 clockwise.
double signedArea(const json& ring) {
  double area = 0.0;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const json& a = ring[i];
    const json& b = ring[(i + 1) % ring.size()];
    area += a[1].get<double>() * b[0].get<double>() - b[1].get<double>() * a[0].get<double>();
  }
  return area / 2.0;
}

}  // namespace

// Field names and types as the QGroundControl dev guide's "Plan File Format" documents them.
TEST_F(FlightExport, QgcPlanHasTheDocumentedFieldsAndTypes) {
  const flight_plan::FlightPlan plan = examplePlan();
  flight_plan::writeQgcPlan(dir_ / "mission.plan", plan, config::ExportOptions{});
  const json doc = readJson(dir_ / "mission.plan");

  EXPECT_EQ(doc.at("fileType"), "Plan");
  EXPECT_TRUE(doc.at("version").is_number_integer());
  EXPECT_EQ(doc.at("version"), 1);
  EXPECT_EQ(doc.at("groundStation"), "QGroundControl");

  const json& m = doc.at("mission");
  EXPECT_EQ(m.at("version"), 2);
  EXPECT_TRUE(m.at("firmwareType").is_number_integer());
  EXPECT_EQ(m.at("firmwareType"), 12);  // MAV_AUTOPILOT_PX4
  EXPECT_EQ(m.at("vehicleType"), 2);    // MAV_TYPE_QUADROTOR
  EXPECT_TRUE(m.at("cruiseSpeed").is_number());
  EXPECT_EQ(m.at("cruiseSpeed"), 3.0);  // the route's vmax
  EXPECT_TRUE(m.at("hoverSpeed").is_number());
  const json& home = m.at("plannedHomePosition");
  ASSERT_TRUE(home.is_array());
  ASSERT_EQ(home.size(), 3u);
  EXPECT_NEAR(home[0].get<double>(), kOrigin.lat, 1e-9);
  EXPECT_NEAR(home[1].get<double>(), kOrigin.lon, 1e-9);
  EXPECT_NEAR(home[2].get<double>(), kOrigin.alt, 1e-6);

  const json& items = m.at("items");
  ASSERT_TRUE(items.is_array());
  ASSERT_EQ(items.size(), 1u + 1u + plan.route.waypoints.size() + 1u);
  for (std::size_t i = 0; i < items.size(); ++i) {
    const json& item = items[i];
    EXPECT_EQ(item.at("type"), "SimpleItem");
    EXPECT_TRUE(item.at("autoContinue").is_boolean());
    EXPECT_TRUE(item.at("command").is_number_integer());
    EXPECT_TRUE(item.at("frame").is_number_integer());
    EXPECT_EQ(item.at("doJumpId"), static_cast<int>(i) + 1);
    ASSERT_TRUE(item.at("params").is_array());
    ASSERT_EQ(item.at("params").size(), 7u);
    for (const json& p : item.at("params")) EXPECT_TRUE(p.is_number());
  }
  EXPECT_EQ(items.front().at("command"), 22);                            // MAV_CMD_NAV_TAKEOFF
  EXPECT_EQ(items.front().at("frame"), 3);                               // relative to home
  EXPECT_NEAR(items.front().at("params")[6].get<double>(), 10.0, 1e-3);  // to the start's height
  EXPECT_EQ(items[1].at("command"), 178);                                // MAV_CMD_DO_CHANGE_SPEED
  EXPECT_EQ(items[1].at("params")[1], 3.0);                              // the cruise speed
  EXPECT_EQ(items.back().at("command"), 20);  // MAV_CMD_NAV_RETURN_TO_LAUNCH

  const json& fence = doc.at("geoFence");
  EXPECT_EQ(fence.at("version"), 2);
  EXPECT_TRUE(fence.at("circles").is_array() && fence.at("circles").empty());
  ASSERT_EQ(fence.at("polygons").size(), 1u);
  const json& polygon = fence.at("polygons")[0];
  EXPECT_EQ(polygon.at("inclusion"), true);
  EXPECT_EQ(polygon.at("version"), 1);
  ASSERT_EQ(polygon.at("polygon").size(), 4u);
  for (const json& vertex : polygon.at("polygon")) ASSERT_EQ(vertex.size(), 2u);
  EXPECT_LT(signedArea(polygon.at("polygon")), 0.0) << "fence must wind clockwise";

  EXPECT_EQ(doc.at("rallyPoints").at("version"), 2);
  EXPECT_TRUE(doc.at("rallyPoints").at("points").is_array());
}

TEST_F(FlightExport, WaypointsCarryTheRoutesPositionsAndCompassHeadings) {
  const flight_plan::FlightPlan plan = examplePlan();
  flight_plan::writeQgcPlan(dir_ / "mission.plan", plan, config::ExportOptions{});
  const json items = readJson(dir_ / "mission.plan").at("mission").at("items");
  const double expected_heading[] = {90.0, 0.0, 270.0, 180.0};
  for (std::size_t i = 0; i < plan.route.waypoints.size(); ++i) {
    const json& item = items[2 + i];
    const planning::Waypoint& w = plan.route.waypoints[i];
    ASSERT_EQ(item.at("command"), 16);  // MAV_CMD_NAV_WAYPOINT
    EXPECT_EQ(item.at("frame"), 3);
    const json& p = item.at("params");
    EXPECT_EQ(p[0], 0.0);  // no hold by default
    EXPECT_EQ(p[1], 1.0);  // acceptance radius
    EXPECT_NEAR(p[3].get<double>(), expected_heading[i], 1e-9);
    // Back to ENU: relative altitude over home at the origin is the ENU height.
    const flight_plan::GeodeticPosition g{p[4].get<double>(), p[5].get<double>(),
                                      p[6].get<double>() + kOrigin.alt};
    EXPECT_LT((plan.frame.toLocal(g) - w.position).norm(), 0.01) << "waypoint " << i;
  }
}

TEST_F(FlightExport, AbsoluteFrameArduPilotAndLandingOptions) {
  const flight_plan::FlightPlan plan = examplePlan();
  config::ExportOptions options = absoluteLanding();
  options.autopilot = config::Autopilot::ArduPilot;
  options.nbv_hold_s = 3.0;
  const std::vector<flight_plan::MissionItem> items = flight_plan::missionItems(plan, options);

  // take-off, speed, (yaw + waypoint) per waypoint, land
  ASSERT_EQ(items.size(), 2u + 2u * plan.route.waypoints.size() + 1u);
  for (std::size_t i = 0; i < plan.route.waypoints.size(); ++i) {
    const flight_plan::MissionItem& yaw = items[2 + 2 * i];
    const flight_plan::MissionItem& wp = items[3 + 2 * i];
    EXPECT_EQ(yaw.command, flight_plan::mav::kCmdConditionYaw);
    EXPECT_DOUBLE_EQ(yaw.params[0], wp.params[3]);         // same heading as the waypoint
    EXPECT_NEAR(yaw.params[1], 0.5 * 180.0 / M_PI, 1e-4);  // the yaw-rate limit, deg/s
    EXPECT_EQ(wp.frame, flight_plan::mav::kFrameGlobal);
    EXPECT_NEAR(wp.params[6], kOrigin.alt + plan.route.waypoints[i].position.z(), 1e-3);
    EXPECT_EQ(wp.params[0], plan.route.waypoints[i].nbv_rank ? 3.0 : 0.0);  // hold at NBVs
  }
  const flight_plan::MissionItem& land = items.back();
  EXPECT_EQ(land.command, flight_plan::mav::kCmdNavLand);
  EXPECT_NEAR(land.params[4], kOrigin.lat, 1e-9);
  EXPECT_NEAR(land.params[5], kOrigin.lon, 1e-9);
  EXPECT_NEAR(land.params[6], kOrigin.alt, 1e-6);

  flight_plan::writeQgcPlan(dir_ / "mission.plan", plan, options);
  EXPECT_EQ(readJson(dir_ / "mission.plan").at("mission").at("firmwareType"), 3);
}

TEST_F(FlightExport, WaypointListParsesBackToTheSameItems) {
  const flight_plan::FlightPlan plan = examplePlan();
  for (config::Autopilot autopilot : {config::Autopilot::PX4, config::Autopilot::ArduPilot}) {
    config::ExportOptions options;
    options.autopilot = autopilot;
    flight_plan::writeWaypointList(dir_ / "mission.waypoints", plan, options);

    std::vector<flight_plan::MissionItem> expected = flight_plan::missionItems(plan, options);
    expected.insert(expected.begin(), flight_plan::homeItem(plan));
    EXPECT_EQ(flight_plan::readWaypointList(dir_ / "mission.waypoints"), expected);
  }

  std::istringstream text(readText(dir_ / "mission.waypoints"));
  std::string line;
  std::getline(text, line);
  EXPECT_EQ(line, "QGC WPL 110");
  std::getline(text, line);  // home: index 0, current 1, MAV_FRAME_GLOBAL, MAV_CMD_NAV_WAYPOINT
  EXPECT_EQ(line.rfind("0\t1\t0\t16\t", 0), 0u) << line;
  EXPECT_EQ(std::count(line.begin(), line.end(), '\t'), 11);
}

TEST_F(FlightExport, MalformedWaypointListsNameFileAndLine) {
  auto errorReading = [&](const std::string& contents) -> std::string {
    const fs::path file = dir_ / "bad.waypoints";
    std::ofstream(file) << contents;
    try {
      flight_plan::readWaypointList(file);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  };
  const std::string ok = "0\t1\t0\t16\t0\t0\t0\t0\t47.3\t8.5\t488\t1\n";
  EXPECT_NE(errorReading("QGC WPL 120\n" + ok).find("bad.waypoints:1"), std::string::npos);
  EXPECT_NE(errorReading("QGC WPL 110\n" + ok + "1\t0\t3\t16\t0\t0\n").find("bad.waypoints:3"),
            std::string::npos);
  EXPECT_NE(errorReading("QGC WPL 110\n" + ok + "1\t0\t3\t16\t0\t0\t0\tx\t47\t8\t5\t1\n")
                .find("not a number"),
            std::string::npos);
  EXPECT_NE(errorReading("QGC WPL 110\n" + ok + ok).find("index 0, expected 1"), std::string::npos);
  EXPECT_NE(errorReading("QGC WPL 110\n").find("no mission items"), std::string::npos);
  EXPECT_EQ(errorReading("QGC WPL 110\r\n" + ok), "");  // CRLF as QGroundControl writes it

  try {
    flight_plan::readWaypointList(dir_ / "missing.waypoints");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.waypoints"), std::string::npos);
  }
}

TEST_F(FlightExport, BadPlansAreRejectedBeforeAnythingIsWritten) {
  flight_plan::FlightPlan empty = examplePlan();
  empty.route.waypoints.clear();
  EXPECT_THROW(flight_plan::writeQgcPlan(dir_ / "a.plan", empty, {}), std::invalid_argument);

  flight_plan::FlightPlan flat = examplePlan();
  flat.geofence.max().z() = flat.geofence.min().z();
  try {
    flight_plan::writeWaypointList(dir_ / "b.waypoints", flat, {});
    FAIL() << "flat box accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("inverted or flat"), std::string::npos);
  }

  flight_plan::FlightPlan still = examplePlan();
  still.limits.vmax = 0.0;
  try {
    flight_plan::missionItems(still, {});
    FAIL() << "zero vmax accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("limits.vmax must be > 0"), std::string::npos);
  }
  config::ExportOptions upside_down;
  upside_down.min_altitude_m = 50.0;
  upside_down.max_altitude_m = 40.0;
  EXPECT_THROW(flight_plan::missionItems(examplePlan(), upside_down), std::invalid_argument);
  EXPECT_TRUE(fs::is_empty(dir_));
}

namespace {

/// The "lon,lat,alt" tuples inside the first <coordinates> after `after` in a KML text.
std::vector<flight_plan::GeodeticPosition> kmlCoordinates(const std::string& kml,
                                                      const std::string& after) {
  const std::size_t from = kml.find("<coordinates>", kml.find(after)) + 13;
  std::istringstream text(kml.substr(from, kml.find("</coordinates>", from) - from));
  std::vector<flight_plan::GeodeticPosition> out;
  for (std::string tuple; text >> tuple;) {
    flight_plan::GeodeticPosition g;
    char comma = 0;
    std::istringstream(tuple) >> g.lon >> comma >> g.lat >> comma >> g.alt;
    out.push_back(g);
  }
  return out;
}

std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_F(FlightExport, KmlShowsRouteNbvsHomeAndFenceWithItsAltitudeMode) {
  const flight_plan::FlightPlan plan = examplePlan();
  flight_plan::writeKml(dir_ / "mission.kml", plan, {});
  const std::string kml = readText(dir_ / "mission.kml");
  EXPECT_EQ(kml.rfind("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml "
                      "xmlns=\"http://www.opengis.net/kml/2.2\">",
                      0),
            0u);
  EXPECT_EQ(occurrences(kml, "<Placemark>"), occurrences(kml, "</Placemark>"));
  EXPECT_EQ(occurrences(kml, "<Placemark>"), 1u + 2u + 1u + 1u);  // route, 2 NBVs, home, fence
  EXPECT_NE(kml.find("<name>NBV 1</name>"), std::string::npos);
  EXPECT_NE(kml.find("<name>NBV 2</name>"), std::string::npos);
  EXPECT_NE(kml.find("heights above home"), std::string::npos);
  EXPECT_EQ(occurrences(kml, "<altitudeMode>relativeToGround</altitudeMode>"), 1u + 2u + 1u);

  const auto route = kmlCoordinates(kml, "<LineString>");
  ASSERT_EQ(route.size(), plan.route.waypoints.size());
  for (std::size_t i = 0; i < route.size(); ++i) {
    flight_plan::GeodeticPosition g = route[i];
    g.alt += kOrigin.alt;  // relative to home, which is at the origin
    EXPECT_LT((plan.frame.toLocal(g) - plan.route.waypoints[i].position).norm(), 0.01) << i;
  }
  const auto ring = kmlCoordinates(kml, "<LinearRing>");
  ASSERT_EQ(ring.size(), 5u);
  EXPECT_EQ(ring.front().lat, ring.back().lat);
  EXPECT_EQ(ring.front().lon, ring.back().lon);

  config::ExportOptions absolute;
  absolute.altitude_frame = config::AltitudeFrame::Absolute;
  flight_plan::writeKml(dir_ / "absolute.kml", plan, absolute);
  const std::string akml = readText(dir_ / "absolute.kml");
  EXPECT_EQ(occurrences(akml, "<altitudeMode>absolute</altitudeMode>"), 1u + 2u + 1u);
  EXPECT_NEAR(kmlCoordinates(akml, "<LineString>")[1].alt, kOrigin.alt + 15.0, 1e-3);
}

TEST_F(FlightExport, GeoJsonFollowsRfc7946) {
  const flight_plan::FlightPlan plan = examplePlan();
  flight_plan::writeGeoJson(dir_ / "mission.geojson", plan, {});
  const json doc = readJson(dir_ / "mission.geojson");
  EXPECT_EQ(doc.at("type"), "FeatureCollection");
  const json& features = doc.at("features");
  ASSERT_EQ(features.size(), 1u + 2u + 1u + 1u);
  for (const json& f : features) {
    EXPECT_EQ(f.at("type"), "Feature");
    EXPECT_TRUE(f.at("properties").is_object());
  }

  const json& line = features[0].at("geometry");
  EXPECT_EQ(line.at("type"), "LineString");
  ASSERT_EQ(line.at("coordinates").size(), plan.route.waypoints.size());
  for (std::size_t i = 0; i < plan.route.waypoints.size(); ++i) {
    const json& c = line.at("coordinates")[i];  // [lon, lat, absolute alt]
    const flight_plan::GeodeticPosition g{c[1].get<double>(), c[0].get<double>(), c[2].get<double>()};
    EXPECT_LT((plan.frame.toLocal(g) - plan.route.waypoints[i].position).norm(), 0.01) << i;
  }
  EXPECT_EQ(features[1].at("properties").at("rank"), 1);
  EXPECT_NEAR(features[1].at("properties").at("height_above_home_m").get<double>(), 15.0, 1e-3);
  EXPECT_NEAR(features[1].at("properties").at("heading_deg").get<double>(), 0.0, 1e-9);
  EXPECT_EQ(features[2].at("properties").at("rank"), 2);

  const json& fence = features.back().at("geometry");
  EXPECT_EQ(fence.at("type"), "Polygon");
  const json& ring = fence.at("coordinates")[0];
  ASSERT_EQ(ring.size(), 5u);
  EXPECT_EQ(ring.front(), ring.back());
  // Counter-clockwise: positive area with x = lon, y = lat (signedArea takes [lat, lon]).
  json latlon = json::array();
  for (std::size_t i = 0; i + 1 < ring.size(); ++i) latlon.push_back({ring[i][1], ring[i][0]});
  EXPECT_GT(signedArea(latlon), 0.0);
}

TEST_F(FlightExport, WritesEveryFileIntoTheFolder) {
  flight_plan::writeFlightExports(dir_ / "out" / "flight", examplePlan(), {});
  for (const char* name : flight_plan::kFlightExportFiles) {
    EXPECT_GT(fs::file_size(dir_ / "out" / "flight" / name), 100u) << name;
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_ / "out" / "flight"), fs::directory_iterator{}),
            std::size(flight_plan::kFlightExportFiles));  // no temporaries left
}

TEST(FlightPlanChecks, AFlyablePlanHasNoViolations) {
  EXPECT_TRUE(flight_plan::checkFlightPlan(examplePlan(), {}, 900.0).empty());
  EXPECT_NO_THROW(flight_plan::requireFlyable(examplePlan(), {}, 900.0));
}

TEST(FlightPlanChecks, EachViolationIsReportedWithItsWaypoint) {
  using Kind = flight_plan::Violation::Kind;
  flight_plan::FlightPlan plan = examplePlan();
  plan.route.waypoints[1].position = {80.0, 20.0, 15.0};  // east of the box
  plan.route.waypoints[2].position.z() = 1.0;             // too low
  plan.home = {0.0, 60.0, 0.0};                           // north of the box
  config::ExportOptions options;
  options.max_altitude_m = 9.0;  // waypoints 0 and 3 at 10 m, waypoint 1 at 15 m
  const double budget_s = 60.0;

  const std::vector<flight_plan::Violation> found = flight_plan::checkFlightPlan(plan, options, budget_s);
  auto has = [&](Kind kind, std::optional<std::size_t> waypoint) {
    return std::any_of(found.begin(), found.end(), [&](const flight_plan::Violation& v) {
      return v.kind == kind && v.waypoint == waypoint;
    });
  };
  EXPECT_TRUE(has(Kind::OutsideGeofence, 1));
  EXPECT_TRUE(has(Kind::BelowMinAltitude, 2));
  EXPECT_TRUE(has(Kind::AboveMaxAltitude, 0));
  EXPECT_TRUE(has(Kind::AboveMaxAltitude, 3));
  EXPECT_TRUE(has(Kind::HomeOutsideGeofence, std::nullopt));
  EXPECT_TRUE(has(Kind::OverBudget, std::nullopt));
  EXPECT_EQ(found.size(), 7u);  // waypoint 1 is both outside and above 9 m

  try {
    flight_plan::requireFlyable(plan, options, budget_s);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("waypoint 1 at (80, 20, 15) m is outside the geofence box"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("waypoint 2 at (-25, 40, 1) m is 1 m above home, below the minimum 2 m"),
              std::string::npos)
        << what;
    EXPECT_NE(
        what.find("flight time 80 s (route 80 s + 2 NBV holds of 0 s) exceeds the budget of 60 s"),
        std::string::npos)
        << what;
  }
}

TEST(FlightPlanChecks, NbvHoldsCountAgainstTheBudget) {
  config::ExportOptions options;
  options.nbv_hold_s = 15.0;  // two NBVs: 80 s + 30 s
  const auto found = flight_plan::checkFlightPlan(examplePlan(), options, 100.0);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].kind, flight_plan::Violation::Kind::OverBudget);
  EXPECT_TRUE(flight_plan::checkFlightPlan(examplePlan(), options, 110.0).empty());
  EXPECT_THROW(flight_plan::checkFlightPlan(examplePlan(), options, 0.0), std::invalid_argument);
}

// ---- the NBV turn (issue 33, item 4) ---------------------------------------------------------

namespace {

/// The example route with the closed loop's half turn in place at each NBV.
flight_plan::FlightPlan turningPlan() {
  flight_plan::FlightPlan plan = examplePlan();
  plan.route = planning::withTurnsAtViews(plan.route, M_PI, plan.limits);
  plan.gaps = {{1, Eigen::Vector3d(34, 20, 0)}, {2, Eigen::Vector3d(-25, 30, 15)}};
  return plan;
}

/// Signed compass turn from heading a to b, deg, the short way (the steps are at most 90°).
double compassTurn(double a, double b) { return std::remainder(b - a, 360.0); }

struct ExportedTurn {
  double degrees = 0.0;  ///< summed compass turn (clockwise positive)
  double hold_s = 0.0;   ///< summed holds of the turn's waypoints
  int steps = 0;
};

/// The turn the NAV_WAYPOINTs at the same position after the waypoint `at` make.
ExportedTurn turnAt(const std::vector<flight_plan::MissionItem>& items, std::size_t at) {
  ExportedTurn t;
  double heading = items[at].params[3];
  for (std::size_t k = at + 1; k < items.size(); ++k) {
    const flight_plan::MissionItem& it = items[k];
    if (it.command == flight_plan::mav::kCmdConditionYaw) continue;
    if (it.command != flight_plan::mav::kCmdNavWaypoint || it.params[4] != items[at].params[4] ||
        it.params[5] != items[at].params[5])
      break;
    t.degrees += compassTurn(heading, it.params[3]);
    heading = it.params[3];
    t.hold_s += it.params[0];
    ++t.steps;
  }
  return t;
}

}  // namespace

TEST(ViewTurn, TheRouteCarriesTheHalfTurnAtEveryNbv) {
  const flight_plan::FlightPlan plain = examplePlan(), turned = turningPlan();
  const auto& w = turned.route.waypoints;
  int nbvs = 0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (!w[i].nbv_rank) continue;
    ++nbvs;
    double turn = 0.0;
    std::size_t k = i + 1;
    for (; k < w.size() && w[k].position == w[i].position; ++k) turn += std::remainder(w[k].yaw - w[k - 1].yaw, 2 * M_PI);
    EXPECT_NEAR(turn, M_PI, 1e-9) << "NBV " << *w[i].nbv_rank;
    EXPECT_NEAR(w[k - 1].t - w[i].t, M_PI / turned.limits.yaw_rate, 1e-9);
  }
  EXPECT_EQ(nbvs, 2);
  // The turns add their time; flying through, the stops they make at the NBVs add more.
  const planning::Route unturned = planning::withTurnsAtViews(plain.route, 0.0, plain.limits);
  EXPECT_GE(turned.route.flight_time_s, unturned.flight_time_s + 2 * M_PI / plain.limits.yaw_rate - 1e-9);
  planning::FlightLimits rest = plain.limits;
  rest.fly_through = false;
  EXPECT_NEAR(planning::withTurnsAtViews(plain.route, M_PI, rest).flight_time_s,
              planning::withTurnsAtViews(plain.route, 0.0, rest).flight_time_s + 2 * M_PI / rest.yaw_rate, 1e-9)
      << "rest to rest, the turns' time exactly";
  EXPECT_EQ(w.back().position, plain.route.waypoints.back().position);
}

TEST(ViewTurn, MavlinkMissionsTurnAsTheRouteDoes) {
  const flight_plan::FlightPlan plan = turningPlan();
  for (const config::Autopilot autopilot : {config::Autopilot::PX4, config::Autopilot::ArduPilot}) {
    config::ExportOptions options;
    options.autopilot = autopilot;
    const auto items = flight_plan::missionItems(plan, options);
    int turns = 0;
    const flight_plan::MissionItem* previous = nullptr;  // the NAV_WAYPOINT before
    for (std::size_t i = 0; i < items.size(); ++i) {
      if (items[i].command != flight_plan::mav::kCmdNavWaypoint) continue;
      const bool in_a_turn = previous && previous->params[4] == items[i].params[4] && previous->params[5] == items[i].params[5];
      previous = &items[i];
      if (in_a_turn) continue;
      const ExportedTurn t = turnAt(items, i);
      if (t.steps == 0) continue;
      ++turns;
      // ENU yaw +180° (counter-clockwise) is a compass turn of −180°, in quarter steps.
      EXPECT_NEAR(t.degrees, -180.0, 1e-3);
      EXPECT_EQ(t.steps, 2);
      EXPECT_NEAR(t.hold_s, M_PI / plan.limits.yaw_rate, 1e-3);
      if (autopilot == config::Autopilot::ArduPilot) {
        // Each step's CONDITION_YAW turns counter-clockwise (param3 −1) to the step's heading.
        for (std::size_t k = i + 1; k < items.size() && k < i + 5; ++k) {
          if (items[k].command != flight_plan::mav::kCmdConditionYaw) continue;
          EXPECT_EQ(items[k].params[2], -1.0);
          EXPECT_EQ(items[k].params[0], items[k + 1].params[3]);
        }
      }
    }
    EXPECT_EQ(turns, 2);
  }
}

// ---- DJI WPML (issue 33, item 3) ------------------------------------------------------------

namespace {

/// The entries of a zip, read with libzip: name → contents.
std::map<std::string, std::string> unzipped(const fs::path& file) {
  int code = 0;
  zip_t* z = zip_open(file.c_str(), ZIP_RDONLY, &code);
  EXPECT_NE(z, nullptr) << "libzip cannot open " << file << " (" << code << ")";
  std::map<std::string, std::string> out;
  if (!z) return out;
  for (zip_int64_t i = 0; i < zip_get_num_entries(z, 0); ++i) {
    zip_stat_t st;
    zip_stat_index(z, zip_uint64_t(i), 0, &st);
    std::string data(st.size, '\0');
    zip_file_t* f = zip_fopen_index(z, zip_uint64_t(i), 0);
    EXPECT_EQ(zip_fread(f, data.data(), st.size), zip_int64_t(st.size));
    zip_fclose(f);
    out[st.name] = data;
  }
  zip_close(z);
  return out;
}

/// An XML document (libxml2), freed on scope exit.
struct Xml {
  explicit Xml(const std::string& text) : doc(xmlReadMemory(text.data(), int(text.size()), "wpml.xml", nullptr, 0)) {}
  ~Xml() { xmlFreeDoc(doc); }
  xmlDocPtr doc;
};

std::string nameOf(const xmlNode* n) {
  const std::string local = reinterpret_cast<const char*>(n->name);
  return n->ns && n->ns->prefix ? reinterpret_cast<const char*>(n->ns->prefix) + (":" + local) : local;
}

std::vector<const xmlNode*> children(const xmlNode* n) {
  std::vector<const xmlNode*> out;
  for (const xmlNode* c = n->children; c; c = c->next)
    if (c->type == XML_ELEMENT_NODE) out.push_back(c);
  return out;
}

/// The element names below `n`, in order, Placemarks counted once at the end.
std::vector<std::string> childNames(const xmlNode* n) {
  std::vector<std::string> names;
  for (const xmlNode* c : children(n))
    if (names.empty() || names.back() != nameOf(c)) names.push_back(nameOf(c));
  return names;
}

const xmlNode* child(const xmlNode* n, const std::string& name) {
  for (const xmlNode* c : children(n))
    if (nameOf(c) == name) return c;
  ADD_FAILURE() << "no " << name << " under " << nameOf(n);
  return n;
}

std::string text(const xmlNode* n) {
  xmlChar* t = xmlNodeGetContent(n);
  std::string s = reinterpret_cast<const char*>(t);
  xmlFree(t);
  return s;
}
double number(const xmlNode* n, const std::string& name) { return std::stod(text(child(n, name))); }

std::vector<const xmlNode*> placemarks(const xmlNode* folder) {
  std::vector<const xmlNode*> out;
  for (const xmlNode* c : children(folder))
    if (nameOf(c) == "Placemark") out.push_back(c);
  return out;
}

const xmlNode* folderOf(const Xml& x) { return child(child(xmlDocGetRootElement(x.doc), "Document"), "Folder"); }

const std::vector<std::string> kMissionConfig = {
    "wpml:flyToWaylineMode", "wpml:finishAction", "wpml:exitOnRCLost", "wpml:executeRCLostAction",
    "wpml:takeOffSecurityHeight", "wpml:globalTransitionalSpeed"};

}  // namespace

TEST_F(FlightExport, DjiKmzHoldsBothWpmlDocumentsInTheSpecsOrder) {
  const flight_plan::FlightPlan plan = turningPlan();
  flight_plan::writeFlightExports(dir_, plan, config::ExportOptions{});
  const auto entries = unzipped(dir_ / flight_plan::kDjiKmzFile);
  ASSERT_EQ(entries.size(), 2u);
  ASSERT_TRUE(entries.count("wpmz/template.kml") && entries.count("wpmz/waylines.wpml"));
  if (std::system("unzip -v >/dev/null 2>&1") == 0) {  // the zip reads with the unzip program too
    const fs::path listing = dir_ / "listing.txt";
    ASSERT_EQ(std::system(("unzip -Z1 " + (dir_ / flight_plan::kDjiKmzFile).string() + " > " + listing.string()).c_str()), 0);
    EXPECT_EQ(readText(listing), "wpmz/template.kml\nwpmz/waylines.wpml\n");
  }

  const Xml waylines(entries.at("wpmz/waylines.wpml")), tmpl(entries.at("wpmz/template.kml"));
  ASSERT_NE(waylines.doc, nullptr);
  ASSERT_NE(tmpl.doc, nullptr);
  const xmlNode* kml = xmlDocGetRootElement(waylines.doc);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(kml->ns->href)), "http://www.opengis.net/kml/2.2");
  const xmlNode* doc = child(kml, "Document");
  EXPECT_EQ(childNames(doc), (std::vector<std::string>{"wpml:missionConfig", "Folder"}));
  std::vector<std::string> config = kMissionConfig;
  config.insert(config.end(), {"wpml:globalRTHHeight", "wpml:droneInfo", "wpml:payloadInfo"});
  EXPECT_EQ(childNames(child(doc, "wpml:missionConfig")), config);
  EXPECT_EQ(text(child(child(doc, "wpml:missionConfig"), "wpml:finishAction")), "goHome");
  EXPECT_EQ(number(child(child(doc, "wpml:missionConfig"), "wpml:droneInfo"), "wpml:droneEnumValue"), 89);  // M350 RTK
  EXPECT_EQ(number(child(child(doc, "wpml:missionConfig"), "wpml:payloadInfo"), "wpml:payloadEnumValue"), 84);  // L2
  const xmlNode* folder = child(doc, "Folder");
  EXPECT_EQ(childNames(folder), (std::vector<std::string>{"wpml:templateId", "wpml:executeHeightMode", "wpml:waylineId",
                                                          "wpml:autoFlightSpeed", "Placemark"}));
  EXPECT_EQ(text(child(folder, "wpml:executeHeightMode")), "relativeToStartPoint");
  const std::vector<std::string> point = {"Point", "wpml:index", "wpml:executeHeight", "wpml:waypointSpeed",
                                          "wpml:waypointHeadingParam", "wpml:waypointTurnParam"};
  for (const xmlNode* p : placemarks(folder)) {
    std::vector<std::string> names = childNames(p);
    if (names.size() == point.size() + 1) {
      EXPECT_EQ(names.back(), "wpml:actionGroup");
      names.pop_back();
    }
    EXPECT_EQ(names, point);
  }

  const xmlNode* tdoc = child(xmlDocGetRootElement(tmpl.doc), "Document");
  EXPECT_EQ(childNames(tdoc), (std::vector<std::string>{"wpml:author", "wpml:missionConfig", "Folder"}));
  config = kMissionConfig;
  config.insert(config.end(), {"wpml:droneInfo", "wpml:payloadInfo"});
  EXPECT_EQ(childNames(child(tdoc, "wpml:missionConfig")), config);
  EXPECT_EQ(childNames(folderOf(tmpl)),
            (std::vector<std::string>{"wpml:templateType", "wpml:templateId", "wpml:waylineCoordinateSysParam",
                                      "wpml:autoFlightSpeed", "wpml:globalWaypointTurnMode", "wpml:gimbalPitchMode",
                                      "wpml:globalHeight", "wpml:globalWaypointHeadingParam", "Placemark"}));
  EXPECT_EQ(placemarks(folderOf(tmpl)).size(), placemarks(folder).size());
}

TEST_F(FlightExport, DjiWaylineFliesTheSameRouteAsTheQgcPlanAndTurnsByActions) {
  const flight_plan::FlightPlan plan = turningPlan();
  flight_plan::writeFlightExports(dir_, plan, config::ExportOptions{});
  const json qgc = readJson(dir_ / "mission.plan");
  // The QGC waypoints, one per position (a turn in place is the same position again).
  std::vector<json> stops;
  for (const json& item : qgc["mission"]["items"]) {
    if (item["command"] != flight_plan::mav::kCmdNavWaypoint) continue;
    const json& p = item["params"];
    if (!stops.empty() && stops.back()["params"][4] == p[4] && stops.back()["params"][5] == p[5]) {
      stops.back()["turn"].push_back(p[3]);
      continue;
    }
    stops.push_back(item);
    stops.back()["turn"] = json::array();
  }
  const Xml waylines(unzipped(dir_ / flight_plan::kDjiKmzFile).at("wpmz/waylines.wpml"));
  const auto marks = placemarks(folderOf(waylines));
  ASSERT_EQ(marks.size(), stops.size());
  int turning = 0;
  for (std::size_t i = 0; i < marks.size(); ++i) {
    const std::string coords = text(child(child(marks[i], "Point"), "coordinates"));
    const double lon = std::stod(coords.substr(0, coords.find(','))), lat = std::stod(coords.substr(coords.find(',') + 1));
    const json& p = stops[i]["params"];
    EXPECT_NEAR(lat, p[4].get<double>(), 1e-7) << "waypoint " << i;
    EXPECT_NEAR(lon, p[5].get<double>(), 1e-7) << "waypoint " << i;
    EXPECT_NEAR(number(marks[i], "wpml:executeHeight"), p[6].get<double>(), 0.01) << "waypoint " << i;
    const double heading = p[3].get<double>();
    EXPECT_NEAR(number(child(marks[i], "wpml:waypointHeadingParam"), "wpml:waypointHeadingAngle"),
                heading > 180 ? heading - 360 : heading, 0.5);
    std::vector<double> rotations;
    std::string pitch;
    for (const xmlNode* c : children(marks[i])) {
      if (nameOf(c) != "wpml:actionGroup") continue;
      for (const xmlNode* a : children(c)) {
        if (nameOf(a) != "wpml:action") continue;
        const std::string func = text(child(a, "wpml:actionActuatorFunc"));
        const xmlNode* param = child(a, "wpml:actionActuatorFuncParam");
        if (func == "rotateYaw") {
          rotations.push_back(number(param, "wpml:aircraftHeading"));
          EXPECT_EQ(text(child(param, "wpml:aircraftPathMode")), "counterClockwise");
        }
        if (func == "gimbalRotate") pitch = text(child(param, "wpml:gimbalPitchRotateAngle"));
      }
    }
    ASSERT_EQ(rotations.size(), stops[i]["turn"].size()) << "waypoint " << i;
    for (std::size_t k = 0; k < rotations.size(); ++k) {
      const double expected = stops[i]["turn"][k].get<double>();
      EXPECT_NEAR(std::remainder(rotations[k] - expected, 360.0), 0.0, 1e-3);
    }
    if (!rotations.empty()) {
      ++turning;
      EXPECT_FALSE(pitch.empty()) << "the gimbal pitches toward the gap at an NBV";
    }
  }
  EXPECT_EQ(turning, 2);
  // NBV 1 at (30, 20, 15) looks at its gap (34, 20, 0): down by atan(15 / 4), clamped to -90.
  EXPECT_NEAR(number(child(child(child(marks[1], "wpml:actionGroup"), "wpml:action"), "wpml:actionActuatorFuncParam"),
                     "wpml:gimbalPitchRotateAngle"),
              -std::atan2(15.0, 4.0) * 180 / M_PI, 1e-3);
}

TEST_F(FlightExport, DjiAbsoluteHeightsAreEgm96AndEllipsoidal) {
  const flight_plan::FlightPlan plan = turningPlan();
  config::ExportOptions options = absoluteLanding();
  options.dji_aircraft = config::DjiAircraft::M300Rtk;
  options.dji_payload = config::DjiPayload::ZenmuseP1;
  const flight_plan::WpmlDocuments docs = flight_plan::wpmlDocuments(plan, options);
  const Xml waylines(docs.waylines_wpml), tmpl(docs.template_kml);
  EXPECT_EQ(text(child(folderOf(waylines), "wpml:executeHeightMode")), "WGS84");
  EXPECT_EQ(text(child(child(folderOf(tmpl), "wpml:waylineCoordinateSysParam"), "wpml:heightMode")), "EGM96");
  const xmlNode* config = child(child(xmlDocGetRootElement(waylines.doc), "Document"), "wpml:missionConfig");
  EXPECT_EQ(number(child(config, "wpml:droneInfo"), "wpml:droneEnumValue"), 60);
  EXPECT_EQ(number(child(config, "wpml:payloadInfo"), "wpml:payloadEnumValue"), 50);
  EXPECT_EQ(text(child(config, "wpml:finishAction")), "autoLand");
  const flight_plan::GeodeticPosition first = plan.frame.toGeodetic(plan.route.waypoints.front().position);
  const double n = flight_plan::egm96Undulation(first.lat, first.lon);
  EXPECT_NEAR(number(placemarks(folderOf(waylines)).front(), "wpml:executeHeight"), first.alt + n, 0.01);
  EXPECT_NEAR(number(placemarks(folderOf(tmpl)).front(), "wpml:height"), first.alt, 0.01);
  EXPECT_NEAR(number(placemarks(folderOf(tmpl)).front(), "wpml:ellipsoidHeight"), first.alt + n, 0.01);
}
