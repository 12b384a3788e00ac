#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>

#include "mission/flight_export.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const mission::GeodeticOrigin kOrigin{47.397742, 8.545594, 488.0};

planning::Waypoint waypoint(double x, double y, double z, double yaw, double t,
                            std::optional<int> rank = std::nullopt) {
  return planning::Waypoint{Eigen::Vector3d(x, y, z), yaw, t, rank};
}

/// A route around a 100 m box: start above home, two NBVs, back above home.
mission::FlightPlan examplePlan() {
  planning::Route route;
  route.waypoints = {waypoint(0, 0, 10, 0.0, 0.0), waypoint(30, 20, 15, M_PI / 2, 20.0, 1),
                     waypoint(-25, 40, 25, M_PI, 50.0, 2), waypoint(0, 0, 10, -M_PI / 2, 80.0)};
  route.flight_time_s = 80.0;
  route.length_m = 150.0;
  return mission::FlightPlan{
      route, Eigen::AlignedBox3d(Eigen::Vector3d(-50, -50, 0), Eigen::Vector3d(50, 50, 40)),
      Eigen::Vector3d(0, 0, 0), mission::LocalFrame(kOrigin)};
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
  const mission::FlightPlan plan = examplePlan();
  mission::writeQgcPlan(dir_ / "mission.plan", plan, mission::ExportOptions{});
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
  EXPECT_EQ(items[1].at("params")[1], 2.0);                              // the cruise speed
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
  const mission::FlightPlan plan = examplePlan();
  mission::writeQgcPlan(dir_ / "mission.plan", plan, mission::ExportOptions{});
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
    const mission::GeodeticPosition g{p[4].get<double>(), p[5].get<double>(),
                                      p[6].get<double>() + kOrigin.alt};
    EXPECT_LT((plan.frame.toLocal(g) - w.position).norm(), 0.01) << "waypoint " << i;
  }
}

TEST_F(FlightExport, AbsoluteFrameArduPilotAndLandingOptions) {
  const mission::FlightPlan plan = examplePlan();
  mission::ExportOptions options;
  options.altitude_frame = mission::AltitudeFrame::Absolute;
  options.autopilot = mission::Autopilot::ArduPilot;
  options.end = mission::MissionEnd::Land;
  options.nbv_hold_s = 3.0;
  const std::vector<mission::MissionItem> items = mission::missionItems(plan, options);

  // take-off, speed, (yaw + waypoint) per waypoint, land
  ASSERT_EQ(items.size(), 2u + 2u * plan.route.waypoints.size() + 1u);
  for (std::size_t i = 0; i < plan.route.waypoints.size(); ++i) {
    const mission::MissionItem& yaw = items[2 + 2 * i];
    const mission::MissionItem& wp = items[3 + 2 * i];
    EXPECT_EQ(yaw.command, mission::mav::kCmdConditionYaw);
    EXPECT_DOUBLE_EQ(yaw.params[0], wp.params[3]);  // same heading as the waypoint
    EXPECT_EQ(wp.frame, mission::mav::kFrameGlobal);
    EXPECT_NEAR(wp.params[6], kOrigin.alt + plan.route.waypoints[i].position.z(), 1e-3);
    EXPECT_EQ(wp.params[0], plan.route.waypoints[i].nbv_rank ? 3.0 : 0.0);  // hold at NBVs
  }
  const mission::MissionItem& land = items.back();
  EXPECT_EQ(land.command, mission::mav::kCmdNavLand);
  EXPECT_NEAR(land.params[4], kOrigin.lat, 1e-9);
  EXPECT_NEAR(land.params[5], kOrigin.lon, 1e-9);
  EXPECT_NEAR(land.params[6], kOrigin.alt, 1e-6);

  mission::writeQgcPlan(dir_ / "mission.plan", plan, options);
  EXPECT_EQ(readJson(dir_ / "mission.plan").at("mission").at("firmwareType"), 3);
}

TEST_F(FlightExport, WaypointListParsesBackToTheSameItems) {
  const mission::FlightPlan plan = examplePlan();
  for (mission::Autopilot autopilot : {mission::Autopilot::PX4, mission::Autopilot::ArduPilot}) {
    mission::ExportOptions options;
    options.autopilot = autopilot;
    mission::writeWaypointList(dir_ / "mission.waypoints", plan, options);

    std::vector<mission::MissionItem> expected = mission::missionItems(plan, options);
    expected.insert(expected.begin(), mission::homeItem(plan));
    EXPECT_EQ(mission::readWaypointList(dir_ / "mission.waypoints"), expected);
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
      mission::readWaypointList(file);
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
    mission::readWaypointList(dir_ / "missing.waypoints");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.waypoints"), std::string::npos);
  }
}

TEST_F(FlightExport, BadPlansAreRejectedBeforeAnythingIsWritten) {
  mission::FlightPlan empty = examplePlan();
  empty.route.waypoints.clear();
  EXPECT_THROW(mission::writeQgcPlan(dir_ / "a.plan", empty, {}), std::invalid_argument);

  mission::FlightPlan flat = examplePlan();
  flat.geofence.max().z() = flat.geofence.min().z();
  try {
    mission::writeWaypointList(dir_ / "b.waypoints", flat, {});
    FAIL() << "flat box accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("inverted or flat"), std::string::npos);
  }

  mission::ExportOptions slow;
  slow.cruise_speed = 0.0;
  try {
    mission::missionItems(examplePlan(), slow);
    FAIL() << "zero cruise speed accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cruise_speed"), std::string::npos);
  }
  EXPECT_TRUE(fs::is_empty(dir_));
}
