#pragma once
#include <Eigen/Core>
#include <optional>
#include <string>

#include "sim_world/world.hpp"

/// A start that is never in collision: where the vehicle rests at home, how high its take-off
/// climbs, and how much space around it may be taken as free before the sensor has seen it,
/// all checked against the ground truth before the mission flies.
namespace sim_world {

/// The vehicle and take-off that a start must fit.
struct StartParams {
  double vehicle_radius_m = 0.5;  ///< the vehicle's bounding sphere, m
  double safety_margin_m = 0.3;   ///< kept from every surface in flight, m
  double climb_m = 25.0;          ///< the take-off climbs this far above the resting position, m
  double free_bubble_radius_m = 1.5;  ///< unknown space this close to the start counts as free, m
  double search_radius_m = 3.0;   ///< a home that does not fit moves this far at most, m
  double search_step_m = 0.25;    ///< spacing of the positions tried, m
};

/// A checked start.
struct Start {
  Eigen::Vector3d home = Eigen::Vector3d::Zero();      ///< on the ground: take-off and landing
  Eigen::Vector3d lift_off = Eigen::Vector3d::Zero();  ///< the vehicle's centre resting at home
  Eigen::Vector3d climb_top = Eigen::Vector3d::Zero(); ///< where the take-off climb ends
  /// The free bubble's radius at lift_off and at climb_top: free_bubble_radius_m, clipped to
  /// the ground truth's clearance there, so the space taken as free is free.
  double lift_off_bubble_m = 0.0, climb_top_bubble_m = 0.0;
  double moved_m = 0.0;  ///< how far home was moved from the one asked for, m
};

/// The vehicle's centre above ground it rests on, m.
constexpr double kGroundClearance = 0.05;

/// The start at `home`, or, where the vehicle does not fit there, at the nearest home within
/// search_radius_m where it does (tried on a grid of search_step_m, each on the ground below
/// it). It fits where: the resting vehicle is inside the box, not inside a solid and touches
/// no surface; the climb column, with the radius and safety margin (less towards the ground
/// it rests on), is free up to climb_top; and climb_top keeps that clearance. The climb ends
/// climb_m above lift_off, below the box top by the radius and margin, and under a ceiling
/// (a surface above home) halfway between the ground and the ceiling, where the vehicle is
/// clearest of both. Throws std::invalid_argument naming the position and why it does not fit
/// when no home within reach does.
Start freeStart(const World& world, const Eigen::Vector3d& home, const StartParams& params);

/// Why the vehicle does not fit at `home` (the same checks as freeStart), or nullopt and the
/// start when it does.
std::optional<std::string> whyNotFree(const World& world, const Eigen::Vector3d& home, const StartParams& params,
                                      Start* start = nullptr);

/// The default home of a world without one: the home nearest the box's (min.x + 4, min.y + 4)
/// corner (in 0.5 m steps over the whole floor) where a vehicle of `params` fits, on the
/// lowest ground of its column that it fits on. Throws std::invalid_argument when there is none.
Eigen::Vector3d defaultHome(const World& world, const StartParams& params);

}  // namespace sim_world
