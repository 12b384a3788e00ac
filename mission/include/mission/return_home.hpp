#pragma once
// The way home at the end of a mission (or when the budget leaves only that).
#include <Eigen/Core>

#include "config/mission_config.hpp"
#include "mission/flight.hpp"
#include "mission/mission_result.hpp"

namespace mission {

/// Gets the vehicle to `above_home` without flying anywhere it has not checked: planned paths
/// (re-validated), else back along its own trajectory (`result.trajectory`) to where a planned
/// path starts, else (that path blocked too) back over the attempt and along the rest of the
/// trajectory, which ends at home, on the ground.
void returnHome(Flight& flight, const config::MissionConfig& config,
                const Eigen::Vector3d& above_home, const MissionResult& result);

}  // namespace mission
