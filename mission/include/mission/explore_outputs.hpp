#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>

#include "mission/exploration_mission.hpp"
#include "report/report.hpp"

namespace mission {

/// A contact as {"t", "position", "phase", "map_free"} (summary.json and checkpoints).
void to_json(nlohmann::json& j, const Contact& contact);
void from_json(const nlohmann::json& j, Contact& contact);
/// A sortie as {"takeoff_t", "landing_t", "surface_at_landing", "ended_by"}.
void to_json(nlohmann::json& j, const Sortie& sortie);
void from_json(const nlohmann::json& j, Sortie& sortie);

/// summary.json of a closed-loop run (issue 7's fields, plus where mission time went). Two
/// clocks: t50_s/t80_s/t95_s and each coverage sample's "t" run on mission time (battery swaps
/// on the ground included; mission_duration_s in all); t50_flight_s/.../"flight_t" on flight
/// time (flight_time_s in all, the sorties' air time). With one battery they agree.
nlohmann::json summaryJson(const MissionResult& result);
/// The same with the world's frame: "world_file_origin", the file coordinates of the outputs'
/// origin (sim_world::World::fileOrigin: a georeferenced world file's shift, else zero), so
/// that file coordinates = world_file_origin + the outputs' positions turned and scaled back by
/// the world settings (up_axis, units, scale: none unless given).
nlohmann::json summaryJson(const MissionResult& result, const sim_world::World& world);

/// What the report page shows of a run (the live view shows it while the run goes on).
report::ReportData exploreReportData(const MissionResult& result, const ExplorationMission& mission,
                             const sim_world::World& world);

/// Writes every output of `nbv explore` into `dir` (created), each file atomically:
/// summary.json, map.bt, cloud.pcd, trajectory.csv, report.html and, where Chromium is
/// installed and `png` is set, report.png (the key figures).
void writeExploreOutputs(const std::filesystem::path& dir, const MissionResult& result,
                         const ExplorationMission& mission, const sim_world::World& world, bool png = true);

}  // namespace mission
