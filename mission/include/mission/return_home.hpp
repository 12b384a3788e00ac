#pragma once
// The way home at the end of a mission (or when the budget leaves only that).
#include <Eigen/Core>
#include <vector>

#include "config/mission_config.hpp"
#include "mission/flight.hpp"
#include "sim_world/trajectory.hpp"

namespace mission {

/// Gets the vehicle to `above_home` without flying anywhere it has not checked: planned paths
/// (re-validated), else back along its own trajectory (`poses`, the flown poses the flight
/// appends to, from this sortie's first at `sortie_begin`) to where a planned path starts, else
/// (that path blocked too) back over the attempt and along the rest of the sortie, which began
/// at home, on the ground.
void returnHome(Flight& flight, const config::MissionConfig& config,
                const Eigen::Vector3d& above_home, const std::vector<sim_world::Pose>& poses,
                std::size_t sortie_begin);

}  // namespace mission
