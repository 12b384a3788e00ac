#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>

#include "mission/exploration_mission.hpp"
#include "report/report.hpp"

namespace mission {

/// A contact as {"t", "position", "phase", "map_free"} (summary.json and checkpoints).
void to_json(nlohmann::json& j, const Contact& contact);
void from_json(const nlohmann::json& j, Contact& contact);

/// summary.json of a closed-loop run (issue 7's fields, plus where mission time went).
nlohmann::json summaryJson(const MissionResult& result);

/// What the report page shows of a run (the live view shows it while the run goes on).
report::ReportData exploreReportData(const MissionResult& result, const ExplorationMission& mission,
                             const sim_world::World& world);

/// Writes every output of `nbv explore` into `dir` (created), each file atomically:
/// summary.json, map.bt, cloud.pcd, trajectory.csv, report.html and, where Chromium is
/// installed and `png` is set, report.png (the key figures).
void writeExploreOutputs(const std::filesystem::path& dir, const MissionResult& result,
                         const ExplorationMission& mission, const sim_world::World& world, bool png = true);

}  // namespace mission
