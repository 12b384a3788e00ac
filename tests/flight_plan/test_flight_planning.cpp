// `nbv plan`'s pipeline (issue 8): a recorded cloud with one known gap gives that gap as NBV 1
// and a flyable route over it; each bad input is a clear error.
#include <gmock/gmock.h>
#include <GeographicLib/Geodesic.hpp>
#include <gtest/gtest.h>
#include <proj.h>

#include <algorithm>
#include <functional>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <octomap/OcTree.h>

#include "../support/las_file.hpp"
#include "flight_plan/flight_planning.hpp"
#include "plan_fixtures.hpp"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct Hole {
  double cx, cy, half;  ///< a square hole of side 2*half
};

/// A 6 m x 6 m ground plane at z = 1 m, 0.3 m spacing, with square holes, as an .xyz file.
fs::path writeGround(const fs::path& dir, const std::vector<Hole>& holes) {
  return plan_fixtures::writeGround(dir / "ground.xyz", 20, 20, [&](double x, double y) {
    return std::any_of(holes.begin(), holes.end(),
                       [&](const Hole& h) { return std::abs(x - h.cx) < h.half && std::abs(y - h.cy) < h.half; });
  });
}

using plan_fixtures::smallConfig;

class FlightPlanning : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("nbv_plan_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    request_.cloud = writeGround(dir_, {Hole{4.0, 2.0, 0.75}}).string();
    request_.box = Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(6, 6, 6));
    request_.start = Eigen::Vector3d(1, 5, 4);
    request_.config = smallConfig();
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path dir_;
  flight_plan::PlanRequest request_;
};

nlohmann::json readJson(const fs::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

std::string readText(const fs::path& file) {
  std::ifstream in(file);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST_F(FlightPlanning, TheGapIsNbvOneAndTheRouteFliesOverItAndBackHome) {
  const flight_plan::PlannedFlight f = flight_plan::planFlight(request_);
  ASSERT_FALSE(f.nbvs.viewpoints.empty());
  const nbv::Viewpoint& top = f.nbvs.viewpoints.front();
  EXPECT_EQ(top.rank, 1);
  EXPECT_LT((top.gap.head<2>().cast<double>() - Eigen::Vector2d(4, 2)).norm(), 1.0);

  // Starts and ends at the start; home is the ground under it.
  const auto& wps = f.route.route.waypoints;
  ASSERT_GE(wps.size(), 3U);
  EXPECT_TRUE(wps.front().position.isApprox(Eigen::Vector3d(1, 5, 4)));
  EXPECT_LT((wps.back().position - Eigen::Vector3d(1, 5, 4)).norm(), 1e-9);
  EXPECT_TRUE(f.home.isApprox(Eigen::Vector3d(1, 5, 1), 1e-6));
  // NBV 1 is flown, viewed from above the hole.
  ASSERT_FALSE(f.route.order.empty());
  EXPECT_EQ(std::count(f.route.order.begin(), f.route.order.end(), 1), 1);
  const auto at_gap = std::find_if(wps.begin(), wps.end(), [](const auto& w) { return w.nbv_rank == 1; });
  ASSERT_NE(at_gap, wps.end());
  EXPECT_LT((at_gap->position.head<2>() - Eigen::Vector2d(4, 2)).norm(), 1.5);
  EXPECT_GT(at_gap->position.z(), 2.0);
  // Within the budget and every limit.
  EXPECT_TRUE(f.violations.empty());
  EXPECT_LE(f.route.route.flight_time_s, f.budget_s);
  EXPECT_NEAR(f.flight_time_s, f.takeoff_s + f.route.route.flight_time_s + f.landing_s, 1e-9);
  EXPECT_GT(f.takeoff_s, 0.0);
  EXPECT_FALSE(f.colliders.empty());
  EXPECT_FALSE(f.gain_cells.empty());

  // Every output, parsed back.
  request_.origin = flight_plan::GeodeticOrigin{47.397742, 8.545594, 488.0};
  const flight_plan::PlannedFlight placed = flight_plan::planFlight(request_);
  const fs::path out = dir_ / "out";
  flight_plan::writePlanOutputs(out, placed, request_);
  const nlohmann::json nbvs = readJson(out / "nbvs.json");
  EXPECT_EQ(nbvs["backend"], "cpu");
  EXPECT_GT(nbvs["steps"].get<int>(), 0);
  EXPECT_EQ(nbvs["nbvs"][0]["rank"], 1);
  EXPECT_EQ(nbvs["nbvs"][0]["view"]["position"].size(), 3U);
  const nlohmann::json route = readJson(out / "route.json");
  EXPECT_EQ(route["waypoints"].size(), wps.size());
  EXPECT_NEAR(route["flight_time_s"].get<double>(), placed.route.route.flight_time_s, 1e-3);
  const nlohmann::json plan = readJson(out / flight_plan::kQgcPlanFile);
  EXPECT_EQ(plan["fileType"], "Plan");
  EXPECT_TRUE(plan["mission"]["items"].is_array());
  const auto items = flight_plan::readWaypointList(out / flight_plan::kWaypointListFile);
  EXPECT_EQ(items.size(), plan["mission"]["items"].size() + 1);  // + home, item 0
  EXPECT_TRUE(fs::exists(out / flight_plan::kKmlFile));
  EXPECT_EQ(readJson(out / flight_plan::kGeoJsonFile)["type"], "FeatureCollection");
  EXPECT_TRUE(fs::exists(out / "report.html"));
  // map.bt is the cloud's OctoMap, as octovis reads it: the ground occupied, the hole not.
  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary((out / "map.bt").string()));
  EXPECT_DOUBLE_EQ(tree.getResolution(), request_.config.map.resolution);
  const octomap::OcTreeNode* ground = tree.search(1.2, 4.2, 1.0);
  ASSERT_NE(ground, nullptr);
  EXPECT_TRUE(tree.isNodeOccupied(ground));
  EXPECT_EQ(tree.search(4.0, 2.0, 1.0), nullptr) << "the hole is unknown";
  const nlohmann::json summary = readJson(out / "plan_summary.json");
  EXPECT_THAT(summary["unknown_space"].get<std::string>(), HasSubstr("optimistic"));
  EXPECT_EQ(summary["nbvs_flown"].size(), placed.route.order.size());
  EXPECT_EQ(summary["geodetic_exports"], "written");

  // Without an origin: no flight-controller missions, and the summary says so.
  request_.origin.reset();
  const fs::path bare = dir_ / "bare";
  flight_plan::writePlanOutputs(bare, f, request_);
  EXPECT_TRUE(fs::exists(bare / "nbvs.json"));
  EXPECT_TRUE(fs::exists(bare / "route.json"));
  EXPECT_FALSE(fs::exists(bare / flight_plan::kQgcPlanFile));
  EXPECT_THAT(readJson(bare / "plan_summary.json")["geodetic_exports"].get<std::string>(),
              HasSubstr("no --origin"));
}

TEST_F(FlightPlanning, OverBudgetDropsTheLeastValuableNbvsAndSaysWhich) {
  request_.cloud = writeGround(dir_, {Hole{1.5, 1.5, 0.6}, Hole{4.5, 4.5, 0.9}}).string();
  request_.start = Eigen::Vector3d(3, 3, 4);
  const flight_plan::PlannedFlight all = flight_plan::planFlight(request_);
  ASSERT_GE(all.route.order.size(), 2U);
  double least = 1e300;
  int least_rank = 0;
  for (const nbv::Viewpoint& v : all.nbvs.viewpoints) {
    if (std::count(all.route.order.begin(), all.route.order.end(), v.rank) > 0 && v.gain < least) {
      least = v.gain;
      least_rank = v.rank;
    }
  }
  // Just too little for the whole route.
  request_.config.mission.flight_time_budget_s -= (all.budget_s - all.route.route.flight_time_s) + 0.01;
  const flight_plan::PlannedFlight fewer = flight_plan::planFlight(request_);
  EXPECT_LT(fewer.route.order.size(), all.route.order.size());
  EXPECT_LE(fewer.route.route.flight_time_s, fewer.budget_s);
  EXPECT_EQ(std::count(fewer.route.order.begin(), fewer.route.order.end(), least_rank), 0);
  const auto dropped = std::find_if(fewer.dropped.begin(), fewer.dropped.end(),
                                    [&](const flight_plan::DroppedView& d) { return d.rank == least_rank; });
  ASSERT_NE(dropped, fewer.dropped.end());
  EXPECT_THAT(dropped->reason, HasSubstr("over budget"));
  EXPECT_EQ(flight_plan::planSummaryJson(fewer, request_)["dropped"].size(), fewer.dropped.size());
}

TEST_F(FlightPlanning, DerivesTheBoxAndTheStartFromTheCloud) {
  request_.box.reset();
  request_.start.reset();
  request_.box_margin_m = 2.0;
  request_.ceiling_m = 6.0;
  const flight_plan::PlannedFlight f = flight_plan::planFlight(request_);
  EXPECT_TRUE(f.box.min().isApprox(Eigen::Vector3d(-2, -2, -1)));
  EXPECT_TRUE(f.box.max().isApprox(Eigen::Vector3d(8, 8, 7)));
  EXPECT_TRUE(f.box.contains(f.start));
  // Near the box's minimum corner, outside the cloud's footprint: the ground there is taken
  // at the cloud's lowest point, home on it, the start take-off altitude above.
  EXPECT_LT(f.start.x(), 0.0);
  EXPECT_LT(f.start.y(), 0.0);
  EXPECT_NEAR(f.home.z(), 1.0, 1e-6);
  EXPECT_NEAR(f.start.z(), 1.0 + request_.config.mission.takeoff_altitude_m, 1e-6);
  EXPECT_FALSE(f.route.order.empty());
}

TEST_F(FlightPlanning, NoPointInTheBoxIsAnErrorNamingTheFile) {
  request_.box = Eigen::AlignedBox3d(Eigen::Vector3d(20, 20, 0), Eigen::Vector3d(30, 30, 10));
  request_.start = Eigen::Vector3d(25, 25, 5);
  try {
    flight_plan::planFlight(request_);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(request_.cloud));
    EXPECT_THAT(e.what(), HasSubstr("lies in the box"));
  }
}

TEST_F(FlightPlanning, AnInvertedOrFlatBoxIsAnError) {
  request_.box = Eigen::AlignedBox3d(Eigen::Vector3d(6, 0, 0), Eigen::Vector3d(0, 6, 6));
  EXPECT_THROW(
      try { flight_plan::planFlight(request_); } catch (const std::invalid_argument& e) {
        EXPECT_THAT(e.what(), HasSubstr("inverted or flat"));
        throw;
      },
      std::invalid_argument);
  EXPECT_THROW(flight_plan::parseBox("0,0,1,6,6,1"), std::invalid_argument);
  EXPECT_THROW(flight_plan::parseBox("0,0,0,-1,6,6"), std::invalid_argument);
}

TEST_F(FlightPlanning, AStartOutsideTheBoxOrInAnObstacleIsAnError) {
  request_.start = Eigen::Vector3d(10, 3, 4);
  try {
    flight_plan::planFlight(request_);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("outside the box"));
  }
  // 0.2 m over the ground, radius + margin 0.5 m: moved up to the nearest free position.
  request_.start = Eigen::Vector3d(1, 5, 1.2);
  request_.config.flight_export.min_altitude_m = 0.5;  // the free position is under a metre up
  const flight_plan::PlannedFlight moved = flight_plan::planFlight(request_);
  EXPECT_NEAR(moved.start.x(), 1.0, 1e-9);
  EXPECT_NEAR(moved.start.y(), 5.0, 1e-9);
  EXPECT_GE(moved.start.z(), 1.5);
  EXPECT_LE((moved.start - *request_.start).norm(), request_.config.world.home_search_radius_m);
  EXPECT_TRUE(moved.route.route.waypoints.front().position.isApprox(moved.start));
  // Not moved further than world.home_search_radius_m: refused, naming the start.
  request_.config.world.home_search_radius_m = 0.2;
  try {
    flight_plan::planFlight(request_);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("the start (1, 5, 1.2) is in an obstacle"));
    EXPECT_THAT(e.what(), HasSubstr("no free position lies within world.home_search_radius_m 0.2 m"));
  }
}

TEST_F(FlightPlanning, ABudgetTooShortForAnyNbvIsAnError) {
  // Take-off and landing (2.5 s each) fit, the flight to any gap and back does not.
  request_.config.mission.flight_time_budget_s = 6.0;
  request_.config.mission.reserve_s = 0.0;
  std::string message;
  try {
    flight_plan::planFlight(request_);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    message = e.what();
  }
  EXPECT_THAT(message, HasSubstr("too short to reach any NBV"));
  EXPECT_THAT(message, HasSubstr("flight_time_budget_s"));
  const std::string takes = "and back takes ";
  const std::size_t at = message.find(takes);
  ASSERT_NE(at, std::string::npos) << message;
  const double cheapest = std::stod(message.substr(at + takes.size()));

  // The cheapest round trip the message names is flown once the budget allows it, even where
  // it is not the most valuable NBV; the others are dropped as over budget.
  request_.config.mission.flight_time_budget_s = 5.0 + cheapest + 0.1;
  const flight_plan::PlannedFlight one = flight_plan::planFlight(request_);
  ASSERT_EQ(one.route.order.size(), 1U);
  EXPECT_LE(one.route.route.flight_time_s, one.budget_s);
  const auto over = std::count_if(one.dropped.begin(), one.dropped.end(), [](const flight_plan::DroppedView& d) {
    return d.reason.find("over budget") != std::string::npos;
  });
  EXPECT_GE(over, 1);
  // Here the cheapest is not NBV 1 (the gap is 4 m away, rim cells are nearer): it was found
  // by trying each NBV alone, and NBV 1 says so.
  EXPECT_NE(one.route.order.front(), 1);
  const auto first = std::find_if(one.dropped.begin(), one.dropped.end(), [](const auto& d) { return d.rank == 1; });
  ASSERT_NE(first, one.dropped.end());
  EXPECT_THAT(first->reason, HasSubstr("alone it takes"));
  EXPECT_EQ(one.dropped.size() + 1U, one.nbvs.viewpoints.size());

  request_.config.mission.flight_time_budget_s = 4.0;  // not even take-off and landing
  EXPECT_THROW(flight_plan::planFlight(request_), std::invalid_argument);
}

TEST(PlanArguments, MalformedTextIsAnErrorQuotingIt) {
  EXPECT_TRUE(flight_plan::parsePosition("1, 2.5,-3").isApprox(Eigen::Vector3d(1, 2.5, -3)));
  const Eigen::AlignedBox3d box = flight_plan::parseBox("0,0,0,6,6,6");
  EXPECT_TRUE(box.max().isApprox(Eigen::Vector3d(6, 6, 6)));
  for (const char* bad : {"1,2", "1,2,3,4", "a,b,c", "1,,3", "1,2,nan", ""}) {
    try {
      flight_plan::parsePosition(bad);
      FAIL() << "accepted " << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr("--start"));
      EXPECT_THAT(e.what(), HasSubstr(std::string("\"") + bad + "\""));
    }
  }
  EXPECT_THROW(flight_plan::parseBox("0,0,0,6,6"), std::invalid_argument);
  EXPECT_THROW(flight_plan::parseBox("0,0,0,6,6,x"), std::invalid_argument);
}

}  // namespace

// ---- the reproductions: surveys in their native CRS (issue 33) ---------------------

namespace {

/// The test ground (6 m square, a hole at (4, 2)) as a survey tile: `at(x, y, z)` turns a
/// position in metres of the tile into the file's coordinates.
std::vector<Eigen::Vector3d> surveyGround(const std::function<Eigen::Vector3d(double, double, double)>& at) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i <= 20; ++i)
    for (int j = 0; j <= 20; ++j) {
      const double x = 0.3 * i, y = 0.3 * j;
      if (!(std::abs(x - 4.0) < 0.75 && std::abs(y - 2.0) < 0.75)) pts.push_back(at(x, y, 1.0));
    }
  return pts;
}

/// PROJ's own (lat, lon) of file coordinates in `crs`.
Eigen::Vector2d projLatLon(const char* crs, double x, double y) {
  PJ_CONTEXT* c = proj_context_create();
  proj_log_level(c, PJ_LOG_NONE);
  PJ* raw = proj_create_crs_to_crs(c, crs, "EPSG:4326", nullptr);
  PJ* op = proj_normalize_for_visualization(c, raw);
  const PJ_COORD r = proj_trans(op, PJ_FWD, proj_coord(x, y, 0, 0));
  proj_destroy(op);
  proj_destroy(raw);
  proj_context_destroy(c);
  return {r.xy.y, r.xy.x};
}

double metresBetween(double lat1, double lon1, double lat2, double lon2) {
  double s = 0.0;
  GeographicLib::Geodesic::WGS84().Inverse(lat1, lon1, lat2, lon2, s);
  return s;
}

}  // namespace

// An AHN4-like LAS 1.2 tile in RD New + NAP (GeoTIFF keys as AHN writes them) at
// x ≈ 121 900, y ≈ 487 400: used to fail with "beyond the map's key range"; now it plans,
// is placed on the earth by its CRS (no --origin), and its exports agree with PROJ.
TEST_F(FlightPlanning, AnAhnTileInRdNewPlansAndIsPlacedByItsCrs) {
  const Eigen::Vector3d corner(121897.0, 487397.0, 10.0);  // NAP heights near 11 m
  nbv_test::LasLayout ahn;
  ahn.vlrs = {{"LASF_Projection", 34735,
               nbv_test::geoKeyDirectory({{1024, 1}, {3072, 28992}, {3076, 9001}, {4096, 5709}, {4099, 9001}})}};
  const fs::path tile = dir_ / "ahn_tile.las";
  std::ofstream(tile, std::ios::binary) << nbv_test::lasFile(
      ahn, surveyGround([&](double x, double y, double z) -> Eigen::Vector3d { return corner + Eigen::Vector3d(x, y, z); }));
  request_.cloud = tile.string();
  request_.box = Eigen::AlignedBox3d(corner, corner + Eigen::Vector3d(6, 6, 6));  // file coordinates
  request_.start = corner + Eigen::Vector3d(1, 5, 4);
  const flight_plan::PlannedFlight f = flight_plan::planFlight(request_);
  ASSERT_TRUE(f.placed());
  EXPECT_THAT(f.frame.crs, HasSubstr("RD New"));
  EXPECT_EQ(f.frame.crs_source, "LAS GeoTIFF keys");
  EXPECT_EQ(f.frame.file_origin, Eigen::Vector3d(121900, 487400, 0));
  EXPECT_THAT(f.frame.vertical_datum, HasSubstr("NAP"));
  ASSERT_FALSE(f.route.order.empty());
  // The start, given in RD New, is exported where PROJ puts it (within 1 cm), at its NAP height.
  const flight_plan::GeodeticPosition start = f.flight->frame.toGeodetic(f.start);
  const Eigen::Vector2d ref = projLatLon("EPSG:28992", request_.start->x(), request_.start->y());
  EXPECT_LT(metresBetween(start.lat, start.lon, ref.x(), ref.y()), 0.01);
  EXPECT_NEAR(start.alt, request_.start->z(), 0.01);
  // NBV 1 is the hole, found in the local frame (the hole's centre is 4, 2 m into the tile).
  const Eigen::Vector3d hole = f.flight->frame.toLocal({projLatLon("EPSG:28992", corner.x() + 4, corner.y() + 2).x(),
                                                         projLatLon("EPSG:28992", corner.x() + 4, corner.y() + 2).y(), 11.0});
  EXPECT_LT((f.nbvs.viewpoints.front().gap.head<2>().cast<double>() - hole.head<2>()).norm(), 1.0);

  const fs::path out = dir_ / "out";
  flight_plan::writePlanOutputs(out, f, request_);
  for (const char* file : {"nbvs.json", "route.json", "plan_summary.json"}) {
    const nlohmann::json frame = readJson(out / file)["frame"];
    EXPECT_EQ(frame["file_origin"], nlohmann::json({121900.0, 487400.0, 0.0})) << file;
    EXPECT_THAT(frame["crs"].get<std::string>(), HasSubstr("RD New")) << file;
    EXPECT_NEAR(frame["origin"]["lat"].get<double>(), 52.4, 0.1) << file;
  }
  for (const char* file : flight_plan::kFlightExportFiles) EXPECT_TRUE(fs::exists(out / file)) << file;
  EXPECT_THAT(readText(out / flight_plan::kKmlFile), HasSubstr("121900"));

  // Absolute altitudes need NAP placed against EGM96: without PROJ's NAP grid, a clear error.
  request_.config.flight_export.altitude_frame = config::AltitudeFrame::Absolute;
  try {
    flight_plan::planFlight(request_);
    ADD_FAILURE() << "absolute altitudes from NAP without its grid";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("NAP height"));
  }
  // --origin besides the CRS: which places the cloud?
  request_.config.flight_export.altitude_frame = config::AltitudeFrame::RelativeToHome;
  request_.origin = flight_plan::GeodeticOrigin{52.0, 5.0, 0.0};
  EXPECT_THROW(flight_plan::planFlight(request_), std::invalid_argument);
}

// A US State Plane excerpt (NAD83 / New York East, US survey feet, NAVD88 heights in feet) at
// x ≈ 637 000, y ≈ 849 000 as a LAS 1.4 point format 6 file with its OGC WKT, as USGS 3DEP
// writes it; the box and start given in the local frame (--bbox-crs local).
TEST_F(FlightPlanning, AStatePlaneExcerptInUsFeetPlansFromItsWkt) {
  const double ft = 1200.0 / 3937.0;
  const Eigen::Vector3d corner(637000.0, 849000.0, 100.0);
  PJ_CONTEXT* c = proj_context_create();
  PJ* crs = proj_create(c, "EPSG:2260+6360");
  const std::string wkt = proj_as_wkt(c, crs, PJ_WKT1_GDAL, nullptr);
  proj_destroy(crs);
  proj_context_destroy(c);
  nbv_test::LasLayout l;
  l.minor = 4;
  l.format = 6;
  l.scale = 0.01;
  l.vlrs = {{"LASF_Projection", 2112, wkt + std::string(1, '\0')}};
  const fs::path tile = dir_ / "state_plane.las";
  std::ofstream(tile, std::ios::binary) << nbv_test::lasFile(
      l, surveyGround([&](double x, double y, double z) -> Eigen::Vector3d { return corner + Eigen::Vector3d(x, y, z) / ft; }));
  request_.cloud = tile.string();
  request_.box.reset();
  request_.start.reset();
  const flight_plan::PlannedFlight f = flight_plan::planFlight(request_);
  ASSERT_TRUE(f.placed());
  EXPECT_THAT(f.frame.crs, HasSubstr("New York East"));
  EXPECT_EQ(f.frame.crs_source, "LAS OGC WKT VLR");
  ASSERT_FALSE(f.route.order.empty());
  // The cloud is 6 m across in the local frame: feet became metres.
  EXPECT_NEAR(f.box.sizes().x(), 6.0 + 2 * request_.box_margin_m, 0.05);
  EXPECT_NEAR(f.home.z(), (corner.z() + 1.0 / ft) * ft, 0.05);
  // The local frame's origin is where PROJ puts the file origin.
  const Eigen::Vector2d ref = projLatLon("EPSG:2260", f.frame.file_origin.x(), f.frame.file_origin.y());
  EXPECT_LT(metresBetween(f.frame.origin->lat, f.frame.origin->lon, ref.x(), ref.y()), 0.01);

  // The same, with the CRS given on the command line for a text cloud and the box in local metres.
  std::string text;
  for (const auto& p : surveyGround([&](double x, double y, double z) -> Eigen::Vector3d { return corner + Eigen::Vector3d(x, y, z) / ft; }))
    text += std::to_string(p.x()) + " " + std::to_string(p.y()) + " " + std::to_string(p.z()) + "\n";
  std::ofstream(dir_ / "state_plane.xyz") << text;
  request_.cloud = (dir_ / "state_plane.xyz").string();
  request_.crs = "EPSG:2260+6360";
  request_.input_frame = flight_plan::InputFrame::Local;
  request_.box = f.box;
  const flight_plan::PlannedFlight g = flight_plan::planFlight(request_);
  EXPECT_EQ(g.frame.crs_source, "--crs");
  EXPECT_TRUE(g.box.isApprox(f.box));
  EXPECT_LT((g.frame.file_origin - f.frame.file_origin).norm(), 1.0);
}

TEST_F(FlightPlanning, EveryNbvIsSweptInPlaceAsTheClosedLoopSweepsIt) {
  request_.config.particle.view_sweep_deg = 180.0;
  const flight_plan::PlannedFlight f = flight_plan::planFlight(request_);
  const auto& w = f.route.route.waypoints;
  int nbvs = 0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (!w[i].nbv_rank) continue;
    ++nbvs;
    double turn = 0.0;
    for (std::size_t k = i + 1; k < w.size() && w[k].position == w[i].position; ++k)
      turn += std::remainder(w[k].yaw - w[k - 1].yaw, 2 * M_PI);
    EXPECT_NEAR(turn, M_PI, 1e-9) << "NBV " << *w[i].nbv_rank;
  }
  EXPECT_EQ(nbvs, int(f.route.order.size()));
}

TEST(PlanMemory, ACloudLargerThanMemoryAllowsIsRefusedBeforeItIsReadWithTheFigures) {
  // Four billion points in a sparse file (no disk used): 48 GB on disk, 192 GB to plan.
  const std::uint64_t points = 4000000000ULL;
  if (nbv::availableHostMemory() >= points * flight_plan::kPlanBytesPerPoint) GTEST_SKIP() << "this host has the memory";
  const fs::path dir = fs::temp_directory_path() / "nbv_plan_memory";
  fs::create_directories(dir);
  const fs::path file = dir / "huge.pcd";
  const std::string header = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " +
                             std::to_string(points) + "\nHEIGHT 1\nPOINTS " + std::to_string(points) + "\nDATA binary\n";
  std::ofstream(file, std::ios::binary) << header;
  fs::resize_file(file, header.size() + 12 * points);
  flight_plan::PlanRequest request;
  request.cloud = file.string();
  try {
    flight_plan::planFlight(request);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(file.string() + ": its 4000000000 points need about 183105 MiB"), std::string::npos) << m;
    EXPECT_NE(m.find("MiB available"), std::string::npos) << m;
  }
  fs::remove_all(dir);
}

TEST_F(FlightPlanning, TheSameCloudGivesTheSameNbvsOnOneThreadAndOnTwo) {
  // A plan's steps follow the box, not the clock: the NBVs do not depend on the machine.
  request_.box.reset();  // derived, with its open edges
  request_.config.particle.simulation.max_time_ms = 800.0;  // a wall-time budget is not used
  std::vector<nlohmann::json> nbvs;
  for (std::uint32_t threads : {1u, 2u}) {
    request_.config.particle.simulation.cpu_threads = threads;
    const flight_plan::PlannedFlight f = flight_plan::planFlight(request_);
    nbvs.push_back(flight_plan::nbvsJson(f.nbvs)["nbvs"]);
    EXPECT_FALSE(nbvs.back().empty());
  }
  EXPECT_EQ(nbvs[0], nbvs[1]);
}

TEST_F(FlightPlanning, ABoxWhoseGridsDoNotFitIsRefusedBeforeTheMapNamingTheFieldAndFigure) {
  request_.box = Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(20000, 20000, 100));
  try {
    flight_plan::planFlight(request_);
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_THAT(e.what(), HasSubstr("hash_cell_size"));
    EXPECT_THAT(e.what(), HasSubstr("2^30 spatial-hash cells"));
  }
}

TEST_F(FlightPlanning, AParticlePlanBeyondTheHostsWorkIsRefusedBeforeTheMapNamingTheFieldAndFigure) {
  // 2^24 particles a tile over 49 tiles (a 448 m square box): 1.6·10^11 particle-steps at
  // the least (200 steps), above 2·10^9 a thread.
  request_.box = Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(448, 448, 8));
  request_.config.particle.simulation.particle_count = 1u << 24;
  request_.config.particle.simulation.cpu_threads = 2;
  try {
    flight_plan::planFlight(request_);
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_THAT(e.what(), HasSubstr("least particle work"));
    EXPECT_THAT(e.what(), HasSubstr("max_particle_steps_per_thread 2e+09 x 2 CPU threads = 4e+09"));
    EXPECT_THAT(e.what(), HasSubstr("particle_count 16777216"));
  }
}
