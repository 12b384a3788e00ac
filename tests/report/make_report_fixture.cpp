// A small synthetic run (a terrain with a building, three NBVs, a route, a flown trajectory,
// coverage of three planners, CPU and CUDA timings) for the browser tests:
//   make_report_fixture DIR            writes DIR/report.html and DIR/fixture.json (its data),
//                                      and the same planned in two sorties in DIR/sorties/
//   make_report_fixture --serve SEC    serves it on 127.0.0.1 (its URL alone on a line of
//                                      stdout) with no NBV; after a line on stdin, publishes
//                                      one more NBV a second; ends after SEC s
#include <Eigen/Core>
#include <chrono>
#include <filesystem>
#include <cmath>
#include <fstream>
#include <iostream>
#include <string>
#include <thread>

#include "report/live_view.hpp"
#include "report/report.hpp"

namespace {

report::ReportData syntheticRun() {
  report::ReportData d;
  // The title tries to end the data script early: the page must escape it.
  d.title = "synthetic · particle · seed 7 </script><b>";
  // The side panel's figures as long as a real run's: the keys and stages of an explore
  // summary, its longest termination, and two values of a plan summary (a path without a
  // space, the unknown-space note).
  d.run = {{"planner", "particle"}, {"world", "synthetic"}, {"seed", 7}, {"backend", "cpu"},
           {"t50_s", 110.6}, {"t80_s", nullptr}, {"t95_s", 412.5},
           {"flight_time_s", 540.0}, {"path_length_m", 1210.3}, {"collisions", 0}, {"landed_home", false},
           {"final_coverage", {{"surface", 0.6856}, {"volume", 0.6773}}},
           {"rounds", 27}, {"rounds_by_goal", {{"frontier", 26}, {"nbvs", 1}}}, {"replans", 1},
           {"rounds_planned_ahead", 25}, {"rounds_discarded", 1},
           {"compute_ms", {{"colliders", 545.83}, {"frontiers", 19.75}, {"nbv", 31.2}, {"route goals", 166.07},
                           {"route legs", 2.30}, {"route order", 954.92}, {"view gain", 382.33}}},
           {"upkeep_ms", {{"collision", 2.03}, {"frontiers", 1641.44}, {"map", 16595.47}}},
           {"round_ms", {{"mean", 889.68}, {"max", 1062.0}}},
           {"mission_time_s", {{"flying", 198.0}, {"initial scan", 5.98}, {"take-off", 13.5},
                               {"waiting for rounds", 1.79}}},
           {"termination", "no gain left: no NBV worth flying to, and every frontier cell lies near cells flown to before"},
           {"cloud", "/home/pilot/surveys/2024-06-03_quarry-north/recorded_cloud_enu_0.05m.pcd"},
           {"unknown_space", "optimistic: a recorded cloud has no sensor origins, so no space is known free; unknown "
                             "space counts as free and the vehicle's safety margin of 0.2 m keeps the clearance from "
                             "the points"}};
  // Ground: a 40 m x 40 m grid; a 10 m x 10 m x 8 m building in the middle, open at one side.
  for (int i = 0; i <= 80; ++i)
    for (int j = 0; j <= 80; ++j) {
      const float x = -20.0F + 0.5F * i, y = -20.0F + 0.5F * j;
      d.cloud.emplace_back(x, y, 0.2F * std::sin(0.3F * x) * std::cos(0.2F * y));
    }
  for (int k = 0; k <= 16; ++k)
    for (int s = 0; s <= 40; ++s) {
      const float z = 0.5F * k, a = -5.0F + 0.25F * s;
      d.cloud.emplace_back(a, -5.0F, z);
      d.cloud.emplace_back(a, 5.0F, z);
      d.cloud.emplace_back(-5.0F, a, z);
      d.colliders.emplace_back(a, 5.0F, z + 0.1F);
    }
  d.gainCellSize = 2.0F;
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j)
      d.gain.push_back({Eigen::Vector3f(6.0F + 2.0F * i, 2.0F * j, 1.0F),
                        static_cast<float>(50 - 10 * (std::abs(i) + std::abs(j)))});
  for (int p = 0; p < 500; ++p) d.particles.emplace_back(std::fmod(p * 0.37F, 20.0F) - 10.0F, std::fmod(p * 0.73F, 20.0F) - 10.0F, 12.0F - std::fmod(p * 0.11F, 12.0F));
  d.nbvs = {{"backend", "cpu"}, {"steps", 800}, {"nbvs", nlohmann::json::array()}};
  const float gains[] = {420.0F, 260.0F, 75.5F};
  for (int r = 0; r < 3; ++r)
    d.nbvs["nbvs"].push_back({{"rank", r + 1}, {"gain", gains[r]}, {"gap", {6.0, -4.0 + 4.0 * r, 1.0}},
                              {"view", {{"position", {14.0, -6.0 + 6.0 * r, 4.0}}, {"yaw", 3.14159}}}});
  d.route = {{"vehicle", {{"radius", 0.5}}}, {"flight_time_s", 61.0}, {"length_m", 60.0},
             {"waypoints", {{{"position", {-15.0, -15.0, 10.0}}, {"yaw", 0.0}, {"t", 0.0}, {"nbv", nullptr}},
                            {{"position", {14.0, -6.0, 4.0}}, {"yaw", 3.1}, {"t", 25.0}, {"nbv", 1}},
                            {{"position", {14.0, 0.0, 4.0}}, {"yaw", 3.1}, {"t", 31.0}, {"nbv", 2}},
                            {{"position", {14.0, 6.0, 4.0}}, {"yaw", 3.1}, {"t", 37.0}, {"nbv", 3}}}}};
  for (int s = 0; s <= 100; ++s) {
    const float t = 0.25F * s;
    d.trajectory.emplace_back(t, -15.0F + 1.16F * t, -15.0F + 0.36F * t, 10.0F - 0.24F * t);
  }
  // The building as ground truth: four walls of two triangles each.
  d.truthVertices = {{-5, -5, 0}, {5, -5, 0}, {5, 5, 0}, {-5, 5, 0}, {-5, -5, 8}, {5, -5, 8}, {5, 5, 8}, {-5, 5, 8}};
  d.truthTriangles = {{0, 1, 5}, {0, 5, 4}, {3, 2, 6}, {3, 6, 7}, {0, 3, 7}, {0, 7, 4}, {4, 5, 6}, {4, 6, 7}};
  for (const auto& [planner, speed] : {std::pair{"particle", 1.0}, {"frontier", 0.7}, {"nbvp", 0.55}}) {
    nlohmann::json points = nlohmann::json::array();
    for (int k = 0; k <= 30; ++k) {
      const double t = 20.0 * k, f = 1.0 - std::exp(-speed * t / 150.0);
      points.push_back({{"t", t}, {"surface", f}, {"volume", 0.9 * f}});
    }
    d.coverage.push_back({{"planner", planner}, {"points", points}});
  }
  for (const auto& [backend, perParticle] : {std::pair{"cpu", 2e-4}, {"cuda", 4e-6}})
    for (int n : {1000, 10000, 100000, 1000000})
      d.bench.push_back({{"backend", backend}, {"particles", n}, {"colliders", 200000},
                         {"ms_per_step", 0.05 + perParticle * n}});
  return d;
}

/// The same run planned over two batteries (`nbv plan`'s route.json with "sorties"): NBV 1,
/// then NBVs 2 and 3, each sortie from the start and back.
report::ReportData inTwoSorties(report::ReportData d) {
  const nlohmann::json& w = d.route["waypoints"];
  d.route["sorties"] = {{{"flight_time_s", 58.0}, {"nbvs", {1}}, {"waypoints", {w[0], w[1], w[0]}}},
                        {{"flight_time_s", 70.0}, {"nbvs", {2, 3}}, {"waypoints", {w[0], w[2], w[3], w[0]}}}};
  return d;
}

/// DIR/report.html and DIR/fixture.json (its data); returns the page's path.
std::filesystem::path writeFixture(const std::filesystem::path& dir, const report::ReportData& data) {
  const auto page = report::writeReport(dir, data);
  std::ofstream(dir / "fixture.json") << report::reportPayload(data).dump();
  return page;
}

}  // namespace

/// The live view as a mission would drive it: the NBVs arrive one by one.
void serve(double seconds) {
  const auto full = syntheticRun();
  auto partial = full;
  partial.nbvs["nbvs"] = nlohmann::json::array();
  report::LiveView view({0, {}});
  view.update(partial);
  view.start();
  std::cout << view.url() << std::endl;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  std::string go;
  std::getline(std::cin, go);  // the test has seen the empty page
  for (const auto& n : full.nbvs["nbvs"]) {
    std::this_thread::sleep_for(std::chrono::seconds(1));
    partial.nbvs["nbvs"].push_back(n);
    view.update(partial);
  }
  std::this_thread::sleep_until(end);
}

int main(int argc, char** argv) {
  if (argc != 2 && !(argc == 3 && std::string(argv[1]) == "--serve")) {
    std::cerr << "usage: make_report_fixture DIR | --serve SECONDS\n";
    return 2;
  }
  try {
    if (argc == 3) {
      serve(std::stod(argv[2]));
      return 0;
    }
    const auto data = syntheticRun();
    std::cout << writeFixture(argv[1], data).string() << "\n";
    std::cout << writeFixture(std::filesystem::path(argv[1]) / "sorties", inTwoSorties(data)).string() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "make_report_fixture: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
