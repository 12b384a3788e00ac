#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mapping/collision_model.hpp"
#include "nbv/viewpoint.hpp"
#include "planning/route_planner.hpp"

namespace planning {

/// `route.json` (DESIGN.md, issue 6): {"vehicle": {"shape", "radius", "size",
/// "safety_margin"}, "waypoints": [{"position": [x,y,z], "yaw": a, "t": s, "nbv": rank|null}],
/// "flight_time_s": T, "length_m": L, "dropped": [{"rank", "reason"}], "timings_ms": {...}}.
std::string routeToJson(const RoutePlan& plan, const mapping::VehicleShape& vehicle);

/// Writes routeToJson atomically (temp file + rename). Throws std::runtime_error naming the
/// file on failure.
void writeRouteJson(const std::string& path, const RoutePlan& plan,
                    const mapping::VehicleShape& vehicle);

/// NBVs in nbvs.json's shape: [{"rank", "gain", "normalized_gain", "gap", "view": {"position",
/// "yaw"}}, ...] (the NBVs of `nbv plan`, and the last round's of `nbv explore`).
nlohmann::json viewpointsJson(const std::vector<nbv::Viewpoint>& viewpoints);

}  // namespace planning
