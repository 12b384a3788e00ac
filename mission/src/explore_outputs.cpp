#include "mission/explore_outputs.hpp"

#include <array>
#include <cstdio>
#include <sstream>

#include "mapping/cloud_io.hpp"
#include "file_formats/atomic_file.hpp"
#include "report/report.hpp"
#include "planning/route_json.hpp"

namespace mission {

namespace {
nlohmann::json optionalSeconds(const std::optional<double>& t) {
  return t ? nlohmann::json(*t) : nlohmann::json(nullptr);
}

std::string trajectoryCsv(const std::vector<sim_world::Pose>& poses) {
  std::ostringstream out;
  out << "t_s,x_m,y_m,z_m,yaw_rad\n";
  char line[160];
  for (const sim_world::Pose& p : poses) {
    std::snprintf(line, sizeof line, "%.3f,%.4f,%.4f,%.4f,%.5f\n", p.t, p.position.x(),
                  p.position.y(), p.position.z(), p.yaw);
    out << line;
  }
  return out.str();
}
}  // namespace

void to_json(nlohmann::json& j, const Contact& c) {
  j = {{"t", c.t}, {"position", {c.position.x(), c.position.y(), c.position.z()}}, {"phase", c.phase},
       {"map_free", c.map_free}};
}

void from_json(const nlohmann::json& j, Contact& c) {
  const auto p = j.at("position").get<std::array<double, 3>>();
  c = {j.at("t").get<double>(), Eigen::Vector3d(p[0], p[1], p[2]), j.at("phase").get<std::string>(),
       j.at("map_free").get<bool>()};
}

void to_json(nlohmann::json& j, const Sortie& s) {
  j = {{"takeoff_t", s.takeoff_t}, {"landing_t", s.landing_t}, {"surface_at_landing", s.surface_at_landing},
       {"ended_by", s.ended_by}};
}

void from_json(const nlohmann::json& j, Sortie& s) {
  s = {j.at("takeoff_t").get<double>(), j.at("landing_t").get<double>(), j.at("surface_at_landing").get<double>(),
       j.at("ended_by").get<std::string>()};
}

nlohmann::json summaryJson(const MissionResult& r, const sim_world::World& world) {
  nlohmann::json j = summaryJson(r);
  const Eigen::Vector3d& o = world.fileOrigin();
  j["world_file_origin"] = {o.x(), o.y(), o.z()};
  return j;
}

nlohmann::json summaryJson(const MissionResult& r) {
  nlohmann::json coverage = nlohmann::json::array();
  for (const CoverageSample& s : r.coverage.samples()) {
    coverage.push_back({{"t", s.t}, {"flight_t", s.flight_t}, {"surface", s.surface}, {"volume", s.volume}});
  }
  nlohmann::json sorties = nlohmann::json::array();
  for (const Sortie& s : r.sorties) {
    sorties.push_back(s);
    sorties.back()["flight_s"] = s.landing_t - s.takeoff_t;
  }
  const auto flightTime = [&](double fraction) {
    return optionalSeconds(r.coverage.timeToSurface(fraction, &CoverageSample::flight_t));
  };
  double mean_round = 0.0, max_round = 0.0;
  for (double ms : r.round_ms) {
    mean_round += ms / static_cast<double>(r.round_ms.size());
    max_round = std::max(max_round, ms);
  }
  return {{"planner", r.planner},
          {"world", r.world},
          {"seed", r.seed},
          {"backend", r.backend},
          {"coverage", coverage},
          {"final_coverage", {{"surface", r.coverage.last().surface}, {"volume", r.coverage.last().volume}}},
          {"t50_s", optionalSeconds(r.coverage.timeToSurface(0.50))},
          {"t80_s", optionalSeconds(r.coverage.timeToSurface(0.80))},
          {"t95_s", optionalSeconds(r.coverage.timeToSurface(0.95))},
          {"t50_flight_s", flightTime(0.50)},
          {"t80_flight_s", flightTime(0.80)},
          {"t95_flight_s", flightTime(0.95)},
          {"flight_time_s", r.flight_time_s},
          {"mission_duration_s", r.trajectory.empty() ? 0.0 : r.trajectory.back().t},
          {"sorties", sorties},
          {"battery_swaps", r.sorties.empty() ? 0 : r.sorties.size() - 1},
          {"exploration_time_s", r.exploration_time_s},
          {"path_length_m", r.path_length_m},
          {"rounds", r.rounds},
          {"rounds_by_goal", r.rounds_by_goal},
          {"replans", r.replans},
          {"replans_asked", r.replans_asked},
          {"route_joins", r.route_joins},
          {"rounds_planned_ahead", r.rounds_planned_ahead},
          {"rounds_discarded", r.rounds_discarded},
          {"compute_ms", r.compute_ms},
          {"upkeep_ms", r.upkeep_ms},
          {"round_ms", {{"mean", mean_round}, {"max", max_round}}},
          {"rounds_trace", {{"t_s", r.round_t}, {"map_nodes", r.round_map_nodes}, {"round_ms", r.round_ms}}},
          {"memory", {{"map_bytes", r.memory.map_bytes}, {"map_leaves", r.memory.map_leaves},
                      {"cloud_points", r.memory.cloud_points}, {"peak_rss_bytes", r.memory.peak_rss_bytes}}},
          {"mission_time_s", r.time_s},
          {"collisions", r.collisions.size()},
          {"contacts", r.collisions},
          {"landed_home", r.landed_home},
          {"termination", r.termination}};
}

namespace {

report::ReportData reportData(const nlohmann::json& summary, const MissionResult& result,
                              const ExplorationMission& mission, const sim_world::World& world) {
  report::ReportData report;
  report.title = "explore · " + result.world + " · " + result.planner + " · seed " +
                 std::to_string(result.seed);
  report.run = summary;
  report.run.erase("coverage");
  report.cloud = mission.cloud().points();
  report.colliders = mission.cloud().colliderPoints();
  report.nbvs = planning::viewpointsJson(result.last_viewpoints);
  planning::RoutePlan last;
  last.route = result.last_route;
  report.route = nlohmann::json::parse(planning::routeToJson(last, mission.config().vehicle));
  for (const sim_world::Pose& p : result.trajectory) {
    report.trajectory.emplace_back(float(p.t), float(p.position.x()), float(p.position.y()),
                                   float(p.position.z()));
  }
  for (const Eigen::Vector3d& v : world.mesh().vertices) report.truthVertices.push_back(v.cast<float>());
  for (const Eigen::Vector3i& t : world.mesh().triangles) report.truthTriangles.push_back(t);
  report.coverage = nlohmann::json::array({{{"planner", result.planner}, {"points", summary["coverage"]}}});
  return report;
}

}  // namespace

void writeExploreOutputs(const std::filesystem::path& dir, const MissionResult& result,
                         const ExplorationMission& mission, const sim_world::World& world, bool png) {
  std::filesystem::create_directories(dir);
  const nlohmann::json summary = summaryJson(result, world);
  file_formats::writeFileAtomically(dir / "summary.json", summary.dump(2) + "\n");
  mission.map().save((dir / "map.bt").string());
  mapping::saveCloud((dir / "cloud.pcd").string(), mission.cloud().points());
  file_formats::writeFileAtomically(dir / "trajectory.csv", trajectoryCsv(result.trajectory));

  const std::filesystem::path page = report::writeReport(dir, reportData(summary, result, mission, world));
  if (png) report::writeReportPng(page, dir / "report.png");
}

report::ReportData exploreReportData(const MissionResult& result, const ExplorationMission& mission,
                             const sim_world::World& world) {
  return reportData(summaryJson(result, world), result, mission, world);
}

}  // namespace mission
