#include "config/mission_config.hpp"

#include <initializer_list>
#include <stdexcept>
#include <string>
#include <utility>

#include "file_formats/number_text.hpp"

namespace config {

namespace {
/// Every strategy's view_sweep_deg.
constexpr const char* kViewSweepDoc =
    "each route ends with a turn in place through this angle (the fixed fan sweeps the view); 0 = none";
const Range kViewSweepRange = Range::between(0.0, 720.0);
/// Keys that were renamed to carry their unit's name: their old names still load, with a
/// deprecation warning naming the new key.
void renamedToNameTheirUnits(ConfigSection& s, std::initializer_list<std::pair<const char*, const char*>> renames) {
  for (const auto& [old_key, new_key] : renames) s.renamed(old_key, new_key);
}

}  // namespace

void bindConfig(ConfigSection& s, MissionParams& p) {
  s.add("flight_time_budget_s", p.flight_time_budget_s,
        "flight time the battery allows, take-off to landing", "s", Range::positive())
      .add("reserve_s", p.reserve_s, "flight time kept back beyond the flight home", "s",
           Range::nonNegative())
      .add("batteries", p.batteries,
           "sorties the mission may fly: when only the way home is left, the vehicle lands at home, "
           "swaps its battery and takes off again while batteries are left; 1 = one flight", "",
           Range::atLeast(1))
      .add("battery_swap_s", p.battery_swap_s,
           "time on the ground at home between two sorties (counts to mission time, not flight time)", "s",
           Range::nonNegative())
      .add("takeoff_altitude_m", p.takeoff_altitude_m,
           "height above home climbed to before the initial scan (capped below the box top)", "m",
           Range::positive())
      .add("coverage_target", p.coverage_target,
           "fraction of the ground-truth surface seen that ends the mission", "",
           Range::aboveUpTo(0.0, 1.0))
      .add("min_gain_threshold", p.min_gain_threshold,
           "the mission ends when no NBV gains more than this", "particles", Range::nonNegative())
      .add("max_rounds", p.max_rounds, "NBV rounds after which the mission ends", "",
           Range::atLeast(1))
      .addChoice("sensor", p.sensor,
                 {{"hokuyo2d", SensorKind::Hokuyo2D},
                  {"lidar3d", SensorKind::Lidar3D},
                  {"depth_camera", SensorKind::DepthCamera}},
                 "simulated scanner on the vehicle")
      .add("seed", p.seed,
           "seed of the run: the procedural world, the sensor's noise, the vehicle's pose error, the "
           "particle simulation, the path planner and nbvp's tree (not the coverage samples: coverage.seed)")
      .check([&p] {
        if (p.reserve_s >= p.flight_time_budget_s) {
          throw std::invalid_argument("reserve_s (" + file_formats::formatNumber(p.reserve_s) +
                                      ") must be less than flight_time_budget_s (" +
                                      file_formats::formatNumber(p.flight_time_budget_s) + ")");
        }
      });
}

void bindConfig(ConfigSection& s, planning::FlightLimits& l) {
  s.add("vmax_mps", l.vmax, "maximum speed", "m/s", Range::positive())
      .add("amax_mps2", l.amax, "maximum acceleration", "m/s^2", Range::positive())
      .add("yaw_rate_radps", l.yaw_rate, "maximum yaw rate", "rad/s", Range::positive())
      .add("fly_through", l.fly_through,
           "fly through a route's corners at the speed each allows, and on into the next route where it is "
           "planned in time; false: stop at every waypoint (the rest-to-rest model; the default, as outdoors fuel "
           "flies slower through: docs/benchmarks.md; bench/explore_fuel.yaml turns it on)")
      .add("corner_deviation_m", l.corner_deviation_m,
           "a corner is flown as the arc within this distance of its vertex at amax (its speed limit); keep it "
           "within the safety margin",
           "m", Range::nonNegative());
  renamedToNameTheirUnits(s, {{"vmax", "vmax_mps"}, {"amax", "amax_mps2"}, {"yaw_rate", "yaw_rate_radps"}});
}

void bindConfig(ConfigSection& s, ExportOptions& o) {
  s.addChoice(
       "altitude_frame", o.altitude_frame,
       {{"relative_to_home", AltitudeFrame::RelativeToHome}, {"absolute", AltitudeFrame::Absolute}},
       "altitudes of the exported positions: above home, or above mean sea level (EGM96; a georeferenced "
       "cloud's heights through its vertical datum)")
      .addChoice("autopilot", o.autopilot,
                 {{"px4", Autopilot::PX4}, {"ardupilot", Autopilot::ArduPilot}},
                 "flight stack the mission is written for")
      .addChoice("end", o.end,
                 {{"return_to_launch", MissionEnd::ReturnToLaunch}, {"land", MissionEnd::Land}},
                 "what the vehicle does after the last waypoint")
      .add("acceptance_radius_m", o.acceptance_radius, "a waypoint counts as reached within it", "m",
           Range::positive())
      .add("nbv_hold_s", o.nbv_hold_s, "hover time at each NBV waypoint", "s", Range::nonNegative())
      .add("min_altitude_m", o.min_altitude_m, "lowest waypoint height above home allowed", "m")
      .add("max_altitude_m", o.max_altitude_m, "highest waypoint height above home allowed", "m")
      .addChoice("dji_aircraft", o.dji_aircraft,
                 {{"m350_rtk", DjiAircraft::M350Rtk}, {"m300_rtk", DjiAircraft::M300Rtk}},
                 "DJI aircraft of mission.kmz (WPML droneInfo)")
      .addChoice("dji_payload", o.dji_payload,
                 {{"zenmuse_l2", DjiPayload::ZenmuseL2},
                  {"zenmuse_l1", DjiPayload::ZenmuseL1},
                  {"zenmuse_p1", DjiPayload::ZenmuseP1},
                  {"h20", DjiPayload::H20},
                  {"h20t", DjiPayload::H20T},
                  {"h20n", DjiPayload::H20N}},
                 "its payload on gimbal port 1 (WPML payloadInfo)")
      .check([&o] {
        if (!(o.min_altitude_m < o.max_altitude_m)) {
          throw std::invalid_argument("min_altitude_m (" + file_formats::formatNumber(o.min_altitude_m) +
                                      ") must be below max_altitude_m (" +
                                      file_formats::formatNumber(o.max_altitude_m) + ")");
        }
      });
  renamedToNameTheirUnits(s, {{"acceptance_radius", "acceptance_radius_m"}});
}

void bindConfig(ConfigSection& s, LoopParams& p) {
  s.add("scan_batch_s", p.scan_batch_s, "sweeps gathered per map insertion", "s", Range::positive())
      .add("revalidate_interval_s", p.revalidate_interval_s,
           "the rest of the route is re-checked against the map this often", "s", Range::positive())
      .add("coverage_interval_s", p.coverage_interval_s, "surface coverage sampled this often", "s",
           Range::positive())
      .add("volume_interval_s", p.volume_interval_s, "volumetric coverage sampled this often", "s",
           Range::positive())
      .add("free_bubble_radius_m", p.free_bubble_radius_m,
           "unknown space this close to home counts as free (the vehicle stands there)", "m",
           Range::nonNegative())
      .add("retrace_step_m", p.retrace_step_m,
           "when no path home is found, the flown trajectory is retraced and a path tried this often",
           "m", Range::positive())
      .add("home_path_factor", p.home_path_factor,
           "the way home is budgeted as this times the straight line", "", Range::atLeast(1.0))
      .add("way_home_check_m", p.way_home_check_m,
           "farther than this from home the path home is planned every round, and the budget takes its flight "
           "time where longer than the straight-line rule's; 0 = never", "m", Range::nonNegative())
      .add("escape_radius_m", p.escape_radius_m,
           "how far the vehicle may move to leave space that scans showed to be blocked", "m",
           Range::nonNegative())
      .add("max_empty_rounds", p.max_empty_rounds,
           "rounds in a row with nowhere to go that end exploration", "", Range::atLeast(1))
      .add("checkpoint_interval_s", p.checkpoint_interval_s,
           "mission time between checkpoints that `nbv explore --resume` goes on from; 0 = none", "s",
           Range::nonNegative())
      .add("plan_ahead_factor", p.plan_ahead_factor,
           "the next round is computed while the route's end is flown, from where it ends, when the "
           "rest takes this times the last round's compute time; 0 = rounds are computed hovering",
           "", Range::nonNegative());
}

void bindConfig(ConfigSection& s, planning::PlanningParams& p) {
  s.add("planner", p.planner, "OMPL planner (RRTConnect, InformedRRTstar or BITstar)")
      .add("time_budget_s", p.time_budget_s, "wall-clock budget per path query", "s",
           Range::positive())
      .add("motion_resolution_m", p.motion_resolution_m,
           "motion-check step; 0 = half the map resolution (never coarser)", "m",
           Range::nonNegative())
      .add("simplify", p.simplify, "shortcut and reduce every path")
      .add("goal_search_radius_m", p.goal_search_radius_m,
           "a blocked view position moves to the nearest free one this close that sees the gap",
           "m", Range::nonNegative())
      .add("goal_alternatives", p.goal_alternatives,
           "alternative view positions tried for an unreachable NBV", "", Range::atLeast(0))
      .add("gain_rate_drop_ratio", p.gain_rate_drop_ratio,
           "drop an NBV when the tour's gain per second rises by more than this ratio (`nbv plan`; "
           "exploration's particle routes take particle.gain_rate_drop_ratio); 0 = keep all",
           "", Range::nonNegative())
      .add("first_goal_by_gain_rate", p.first_goal_by_gain_rate,
           "the route starts at the goal whose own leg has the best gain per second (`nbv plan`; "
           "exploration's particle routes take particle.first_goal_by_gain_rate)")
      .add("exact_order_max", p.exact_order_max, "tours up to this size are ordered exactly",
           "NBVs", Range::between(1, 16))
      .add("order_restarts", p.order_restarts, "random restarts of the heuristic order", "",
           Range::atLeast(0))
      .add("threads", p.threads,
           "threads for the goal search, the cost matrix and the vehicle legs searched ahead; 0 = all "
           "hardware threads", "", Range::nonNegative());
  bindConfig(s.section("flight", "the vehicle's kinematic limits"), p.limits);
}

void bindConfig(ConfigSection& s, mapping::MapParams& p) {
  s.add("resolution_m", p.resolution, "OctoMap leaf edge", "m", Range::positive())
      .add("max_range_m", p.max_range, "longer beams only clear free space; <= 0: unlimited", "m")
      .add("free_range_m", p.free_range,
           "beams clear free space only this far (hits beyond still count); bounds what a heading error "
           "moves; <= 0: unlimited",
           "m")
      .add("no_return_clear_range_m", p.no_return_clear_range,
           "no-return beams clear free space this far", "m", Range::nonNegative())
      .add("prob_hit", p.prob_hit, "probability that a hit cell is occupied", "",
           Range::aboveUpTo(0.5, 1.0))
      .add("prob_miss", p.prob_miss, "probability that a traversed cell is occupied", "",
           Range::between(0.0, 0.5))
      .add("clamp_min", p.clamp_min, "lower occupancy clamp", "", Range::between(0.0, 1.0))
      .add("clamp_max", p.clamp_max, "upper occupancy clamp", "", Range::between(0.0, 1.0))
      .add("occupancy_threshold", p.occupancy_threshold, "occupied above this probability", "",
           Range::between(0.0, 1.0))
      .add("pin_after_hit_scans", p.pin_after_hit_scans,
           "a cell that returned beams in this many scans is never cleared again (thin structures "
           "stay in the map); 0 = OctoMap's rule", "scans", Range::between(0, 255))
      .add("threads", p.threads, "ray-casting threads; 0 = all hardware threads", "",
           Range::atLeast(0))
      .add("fused_voxel_m", p.fused_voxel, "de-duplication voxel of the fused cloud", "m",
           Range::positive())
      .add("collider_voxel_m", p.collider_voxel, "voxel of the collider cloud handed to nbv", "m",
           Range::positive())
      .check([&p] { p.validate(); });
  renamedToNameTheirUnits(s, {{"resolution", "resolution_m"}, {"max_range", "max_range_m"}, {"free_range", "free_range_m"}, {"no_return_clear_range", "no_return_clear_range_m"}, {"fused_voxel", "fused_voxel_m"}, {"collider_voxel", "collider_voxel_m"}});
}

void bindConfig(ConfigSection& s, mapping::VehicleShape& v) {
  s.addChoice("shape", v.kind,
              {{"sphere", mapping::VehicleShape::Kind::Sphere},
               {"box", mapping::VehicleShape::Kind::Box},
               {"cylinder", mapping::VehicleShape::Kind::Cylinder}},
              "collision volume of the vehicle")
      .add("size_m", v.size, "sphere: [radius, -, -]; box: half extents; cylinder: [radius, -, half height]",
           "m", Range::positive())
      .add("safety_margin_m", v.safety_margin, "added to every extent before checking", "m",
           Range::nonNegative())
      .check([&v] { v.validate(); });
  renamedToNameTheirUnits(s, {{"size", "size_m"}, {"safety_margin", "safety_margin_m"}});
}

void bindConfig(ConfigSection& s, nbv::SimulationParams& p) {
  s.add("particle_radius_m", p.particle_radius, "particle radius r", "m", Range::positive())
      .add("particle_count", p.particle_count, "particles poured (ids are stored in a float: at most 2^24)", "",
           Range::between(1, 16777216))
      .add("spawn_speed_mps", p.spawn_speed, "random speed given at (re)spawn", "m/s",
           Range::nonNegative())
      .add("collider_radius_m", p.collider_radius, "radius of each collider point", "m",
           Range::positive())
      .add("collider_min_distance_m", p.collider_min_distance,
           "downsampling distance d (< 2r); 0 = 2r less the tunnelling margin", "m",
           Range::nonNegative())
      .add("spring_per_s2", p.spring, "DEM normal stiffness per unit mass", "1/s^2", Range::positive())
      .add("particle_damping_per_s", p.particle_damping, "damping against particles", "1/s",
           Range::nonNegative())
      .add("collider_damping_per_s", p.collider_damping, "damping against colliders", "1/s",
           Range::nonNegative())
      .add("shear_per_s", p.shear, "tangential damping", "1/s", Range::nonNegative())
      .add("attraction_per_s2", p.attraction, "attraction along the contact", "1/s^2",
           Range::nonNegative())
      .add("timestep_s", p.timestep, "integration step", "s", Range::positive())
      .add("gravity_mps2", p.gravity, "gravity along -z", "m/s^2", Range::positive())
      .add("global_damping_per_s", p.global_damping, "velocity decay rate", "1/s", Range::nonNegative())
      .add("wall_restitution", p.wall_restitution, "velocity kept (reversed) at box walls", "",
           Range::between(0.0, 1.0))
      .add("max_displacement_fraction", p.max_displacement_fraction,
           "largest move per step, as a fraction of r (no tunnelling)", "",
           Range::aboveUpTo(0.0, 1.0))
      .add("skip_free_fall", p.skip_free_fall,
           "place particles just above the colliders and count them once below (false: the paper's whole fall)")
      .add("free_fall_clearance_m", p.free_fall_clearance,
           "height kept above the highest and below the lowest collider near a column (>= 2r)", "m",
           Range::nonNegative())
      .add("free_fall_reach_m", p.free_fall_reach, "horizontal radius of a column's colliders", "m",
           Range::nonNegative())
      .add("hash_cell_size_m", p.hash_cell_size, "spatial-hash cell edge (>= 2r); 0 = 2r", "m",
           Range::nonNegative())
      .addChoice("cell_order", p.cell_order,
                 {{"linear", nbv::CellOrder::Linear}, {"morton", nbv::CellOrder::Morton}},
                 "order of the spatial-hash cells")
      .add("cell_list_max_particles", p.cell_list_max_particles,
           "up to this many particles the GPU uses cell lists instead of a sort; 0 = always sort")
      .add("lanes_per_particle", p.lanes_per_particle,
           "GPU threads sharing one particle's contact search on cell lists: 1, 2, 4, 8, 16 or 32; 0 = fill the device once")
      .add("gain_cell_horizontal_m", p.gain_cell_horizontal, "information-gain cell in x and y", "m",
           Range::positive())
      .add("gain_cell_vertical_m", p.gain_cell_vertical, "information-gain cell in z", "m",
           Range::positive())
      .add("max_steps", p.max_steps, "step budget per round", "", Range::atLeast(1))
      .add("max_time_ms", p.max_time_ms, "wall-time budget per round; 0 = none", "ms",
           Range::nonNegative())
      .add("check_interval", p.check_interval, "steps between convergence checks", "",
           Range::atLeast(1))
      .add("min_gain_events", p.min_gain_events, "floor hits before a round may converge")
      .add("convergence_tolerance", p.convergence_tolerance,
           "largest change of a normalised gain between checks that counts as stable", "",
           Range::positive())
      .add("stable_checks", p.stable_checks, "stable checks in a row that mean converged", "",
           Range::atLeast(1))
      .add("fall_steps_factor", p.fall_steps_factor,
           "> 0: a run's (a tile's) step budget is this many falls of its box's drop, in place of max_time_ms "
           "(at least min_fall_steps, at most max_steps); 0 = off (nbv plan: 2)", "", Range::nonNegative())
      .add("min_fall_steps", p.min_fall_steps, "floor of the fall_steps_factor budget", "", Range::atLeast(1))
      .add("count_open_edges", p.count_open_edges,
           "floor hits outside the colliders' footprint (where a cloud ends) count for gaps (nbv plan: always false)")
      .add("max_viewpoints", p.max_viewpoints, "NBVs returned after merging", "", Range::atLeast(1))
      .add("candidate_cells", p.candidate_cells, "top gain cells considered before merging", "",
           Range::atLeast(1))
      .add("merge_radius_m", p.merge_radius, "NBVs closer than this merge", "m", Range::nonNegative())
      .add("view_lift_m", p.view_lift, "first height tried above a gap", "m", Range::nonNegative())
      .add("view_lift_max_m", p.view_lift_max, "highest height tried above a gap", "m",
           Range::nonNegative())
      .add("view_standoff_m", p.view_standoff, "horizontal set-back toward the vehicle", "m",
           Range::nonNegative())
      .add("view_clearance_m", p.view_clearance, "free radius around a view position", "m",
           Range::nonNegative())
      .add("tile_size_m", p.tile_size,
           "a box wider than tile_size_m + 2 tile_overlap_m is simulated in tiles of this core edge, "
           "each with the paper box's particle density, candidate cells and step/time budget; 0 = one box",
           "m", Range::nonNegative())
      .add("tile_overlap_m", p.tile_overlap, "each tile is simulated this much wider than its core on every side",
           "m", Range::nonNegative())
      .add("cpu_threads", p.cpu_threads, "CPU backend threads (a tiled box: tiles run at once); 0 = all hardware threads");
  renamedToNameTheirUnits(s, {{"particle_radius", "particle_radius_m"}, {"spawn_speed", "spawn_speed_mps"}, {"collider_radius", "collider_radius_m"}, {"collider_min_distance", "collider_min_distance_m"}, {"spring", "spring_per_s2"}, {"particle_damping", "particle_damping_per_s"}, {"collider_damping", "collider_damping_per_s"}, {"shear", "shear_per_s"}, {"attraction", "attraction_per_s2"}, {"timestep", "timestep_s"}, {"gravity", "gravity_mps2"}, {"global_damping", "global_damping_per_s"}, {"free_fall_clearance", "free_fall_clearance_m"}, {"free_fall_reach", "free_fall_reach_m"}, {"hash_cell_size", "hash_cell_size_m"}, {"gain_cell_horizontal", "gain_cell_horizontal_m"}, {"gain_cell_vertical", "gain_cell_vertical_m"}, {"merge_radius", "merge_radius_m"}, {"view_lift", "view_lift_m"}, {"view_lift_max", "view_lift_max_m"}, {"view_standoff", "view_standoff_m"}, {"view_clearance", "view_clearance_m"}});
}

void bindConfig(ConfigSection& s, ParticleStrategyParams& p) {
  s.add("inject_backend_failure_round", p.inject_backend_failure_round,
        "fault injection: the backend fails at this round and the CPU takes over; 0 = never", "",
        Range::atLeast(0));
  s.addChoice("backend", p.backend,
              {{"auto", nbv::Backend::Auto}, {"cpu", nbv::Backend::Cpu}, {"cuda", nbv::Backend::Cuda}},
              "where particles run: auto picks CUDA when a device answers")
      .add("nbv_goals", p.nbv_goals,
           "the particle NBVs are goals; false: the simulation is not run and the frontier goals and "
           "fallback fly alone (an ablation)")
      .add("frontier_fallback", p.frontier_fallback,
           "fly to the nearest frontier when no NBV is worth it (regions without points)")
      .add("route_nbvs", p.route_nbvs,
           "the route is flown up to this many NBVs, then planned again; 0 = the whole route", "",
           Range::atLeast(0))
      .add("view_sweep_deg", p.view_sweep_deg, kViewSweepDoc, "deg", kViewSweepRange)
      .add("view_sweep_on_arrival", p.view_sweep_on_arrival,
           "that turn is swept while the route's last segment arrives, as far as it has time to spare; the rest in place")
      .add("visited_gap_radius_m", p.visited_gap_radius_m,
           "a gap this close to one already flown to is not flown to again; 0 = no memory", "m",
           Range::nonNegative())
      .add("unreachable_rest_rounds", p.unreachable_rest_rounds,
           "a goal the route found no path to, and a frontier cell that gave no goal, is left out of this many rounds after; 0 = tried every round",
           "rounds", Range::atLeast(0))
      .add("min_unknown_in_view", p.min_unknown_in_view,
           "an NBV whose view position sees fewer unknown cells is not flown to; 0 = no check",
           "cells", Range::nonNegative())
      .add("route_by_unknown_in_view", p.route_by_unknown_in_view,
           "the route weighs NBVs by the unknown cells their views see, not by particles")
      .add("gain_rate_drop_ratio", p.gain_rate_drop_ratio,
           "planning.gain_rate_drop_ratio for this strategy's routes (planning's own serves `nbv "
           "plan`); 0 = keep every reachable goal",
           "", Range::nonNegative())
      .add("first_goal_by_gain_rate", p.first_goal_by_gain_rate,
           "planning.first_goal_by_gain_rate for this strategy's routes (planning's own serves `nbv plan`)")
      .add("frontier_goals", p.frontier_goals,
           "frontier cells spread over the map that join the NBVs as goals each round (needs "
           "route_by_unknown_in_view); 0 = frontiers only as the fallback", "", Range::atLeast(0))
      .add("gap_weight", p.gap_weight,
           "a goal's unknown in view is weighed by 1 + this x the share of the round's particle gain through gaps "
           "its view sees (needs route_by_unknown_in_view); 0 = the unknown alone", "", Range::nonNegative())
      .add("gap_weight_max_unknown", p.gap_weight_max_unknown,
           "gap_weight applies only in rounds whose frontier goals all see fewer unknown cells (the late phase); "
           "0 = every round", "cells", Range::nonNegative())
      .add("simulate_below_unknown", p.simulate_below_unknown,
           "the late phase: the simulation runs (and NBVs join the goals) only in rounds after one whose frontier "
           "goals all saw fewer unknown cells, or none; needs frontier_goals > 0 to apply; 0 = every round",
           "cells", Range::nonNegative())
      .add("pour_margin_m", p.pour_margin_m,
           "the particles are poured only over the previous round's frontier goals in x and y widened by this, at the "
           "box's particle density; 0 = over the whole box", "m", Range::nonNegative())
      .addChoice("nbv_view", p.nbv_view, {{"above", NbvView::Above}, {"beside", NbvView::Beside}},
                 "where an NBV's view stands: above (view_lift_m over the gap) or beside (as a frontier goal's, "
                 "frontier_goal_standoff_m out on the gap's free side, facing it)")
      .add("pour_min_particles", p.pour_min_particles, "fewest particles poured over a sub-box (pour_margin_m)", "",
           Range::atLeast(1))
      .add("frontier_goal_spacing_m", p.frontier_goal_spacing_m, "frontier goals: one per cube of this edge",
           "m", Range::positive())
      .add("frontier_goal_standoff_m", p.frontier_goal_standoff_m,
           "a frontier goal is seen from this far out on its cell's free side, where there is room; 0 = "
           "nearest the cell", "m", Range::nonNegative())
      .add("view_gain_rays", p.view_gain_rays, "rays cast from a view position", "",
           Range::atLeast(1))
      .add("view_gain_range_m", p.view_gain_range_m, "unknown cells counted this far", "m",
           Range::positive())
      .add("view_gain_max_elevation_deg", p.view_gain_max_elevation_deg,
           "rays that count a view's unknown rise no higher above the horizontal; 90 = the whole sphere",
           "deg", Range::between(-90.0, 90.0))
      .check([&p] {
        if (!p.nbv_goals && p.frontier_goals == 0 && !p.frontier_fallback) {
          throw std::invalid_argument(
              "nbv_goals: false, frontier_goals: 0 and frontier_fallback: false leave the particle strategy "
              "no goal to fly to");
        }
        if (p.frontier_goals > 0 && !p.route_by_unknown_in_view) {
          throw std::invalid_argument("frontier_goals (" + std::to_string(p.frontier_goals) +
                                      ") needs route_by_unknown_in_view: true (NBVs and frontiers are "
                                      "weighed alike only by the unknown their views see)");
        }
        if (p.gap_weight > 0.0 && (!p.nbv_goals || !p.route_by_unknown_in_view)) {
          throw std::invalid_argument("gap_weight (" + file_formats::formatNumber(p.gap_weight) +
                                      ") needs nbv_goals: true (the particles' gaps) and route_by_unknown_in_view: "
                                      "true (it weighs the unknown in view)");
        }
      });
  bindConfig(s.section("simulation", "the particle simulation (Adler et al.)"), p.simulation);
}

void bindConfig(ConfigSection& s, FrontierStrategyParams& p) {
  s.add("min_cluster_size", p.frontiers.min_cluster_size, "smaller frontier clusters are noise",
        "cells", Range::atLeast(1))
      .add("max_candidates", p.max_candidates, "frontier cells tried, nearest first", "",
           Range::atLeast(1))
      .add("goal_radius_m", p.goal_radius_m,
           "view positions are searched this far from a frontier cell", "m", Range::positive())
      .add("min_goal_distance_m", p.min_goal_distance_m,
           "frontier cells closer to the vehicle are not goals", "m", Range::nonNegative())
      .add("goal_candidates", p.goal_candidates, "view positions tried per cluster", "",
           Range::atLeast(1))
      .add("max_visits", p.max_visits,
           "a frontier cell within goal_radius_m of this many cells flown to before is not a goal again; 0 = no memory",
           "", Range::nonNegative())
      .add("threads", p.frontiers.threads,
           "threads that spread frontier cells as goals; 0 = all hardware threads (one per 32768 cells at most)",
           "", Range::nonNegative())
      .add("view_sweep_deg", p.view_sweep_deg, kViewSweepDoc, "deg", kViewSweepRange);
}

void bindConfig(ConfigSection& s, NbvpStrategyParams& p) {
  s.add("tree_nodes", p.tree_nodes, "RRT nodes grown before the best branch is chosen", "",
        Range::atLeast(1))
      .add("max_tree_nodes", p.max_tree_nodes,
           "the tree grows on to this many while no node sees min_gain", "", Range::atLeast(1))
      .add("max_edge_m", p.max_edge_m, "RRT steering step", "m", Range::positive())
      .add("lambda_per_m", p.lambda, "distance discount of the gain", "1/m", Range::nonNegative())
      .add("gain_range_m", p.gain_range_m, "unknown cells counted this far", "m", Range::positive())
      .add("gain_rays", p.gain_rays, "rays cast per node", "", Range::atLeast(1))
      .add("min_gain", p.min_gain, "exploration ends when no node of the grown tree sees more",
           "cells", Range::nonNegative())
      .add("view_sweep_deg", p.view_sweep_deg, kViewSweepDoc, "deg", kViewSweepRange)
      .check([&p] {
        if (p.max_tree_nodes < p.tree_nodes) {
          throw std::invalid_argument("max_tree_nodes (" + std::to_string(p.max_tree_nodes) +
                                      ") must be at least tree_nodes (" +
                                      std::to_string(p.tree_nodes) + ")");
        }
      });
  renamedToNameTheirUnits(s, {{"lambda", "lambda_per_m"}});
}

void bindConfig(ConfigSection& s, FuelStrategyParams& p) {
  s.add("cluster_min_area_m2", p.cluster_min_area_m2,
        "frontier clusters of this area or less are dropped (FUEL: cluster_min 100 cells of 0.1 m)", "m^2",
        Range::nonNegative())
      .add("cluster_size_xy_m", p.cluster_size_xy_m,
           "a cluster reaching farther from its centroid in x-y is split along its principal axis (cluster_size_xy)", "m",
           Range::positive())
      .add("downsample_voxel_m", p.downsample_voxel_m,
           "voxel of the down-sampled cells viewpoints are judged by (down_sample 3 x 0.1 m)", "m", Range::positive())
      .add("min_frontier_height_m", p.min_frontier_height_m,
           "frontier cells lower above the box floor are ground noise (FUEL: 0.4 m); not scaled", "m",
           Range::nonNegative())
      .add("candidate_rmin_m", p.candidate_rmin_m, "innermost ring of viewpoint samples (candidate_rmin)", "m",
           Range::nonNegative())
      .add("candidate_rmax_m", p.candidate_rmax_m, "outermost ring (candidate_rmax)", "m", Range::nonNegative())
      .add("candidate_rnum", p.candidate_rnum, "ring spacing (rmax - rmin) / rnum (candidate_rnum)", "",
           Range::atLeast(1))
      .add("candidate_dphi_deg", p.candidate_dphi_deg, "sample spacing around a ring (candidate_dphi)", "deg",
           Range::aboveUpTo(0.0, 360.0))
      .add("min_visible_cells", p.min_visible_cells,
           "a sample is a viewpoint when it sees more of the cluster's down-sampled cells (min_visib_num)", "cells",
           Range::atLeast(0))
      .add("min_candidate_dist_m", p.min_candidate_dist_m,
           "a cluster's top viewpoint is its best one at least this far from the vehicle (min_candidate_dist)", "m",
           Range::nonNegative())
      .add("refine_local", p.refine_local, "refine the viewpoints of the tour's next clusters (refine_local)")
      .add("refined_num", p.refined_num, "clusters of the tour refined at most (refined_num)", "", Range::atLeast(1))
      .add("refined_radius_m", p.refined_radius_m,
           "refinement stops after the first cluster farther than this, once two are in (refined_radius)", "m",
           Range::nonNegative())
      .add("top_view_num", p.top_view_num, "viewpoints per refined cluster at most (top_view_num)", "",
           Range::atLeast(1))
      .add("max_decay", p.max_decay,
           "a refined cluster's viewpoints see more than this share of its best one's cells (max_decay)", "",
           Range::between(0.0, 1.0))
      .add("w_dir", p.w_dir,
           "motion consistency: this times the angle between the vehicle's motion and its first leg is added to "
           "the leg's travel time (w_dir)", "s/rad", Range::nonNegative())
      .add("blocked_length_m", p.blocked_length_m,
           "a blocked leg without a way found is costed as this long (FUEL's searchPath fallback); not scaled", "m",
           Range::positive())
      .add("cost_grid_step_m", p.cost_grid_step_m,
           "a blocked leg is costed by the shortest way through known free space on a grid of this step (FUEL's A*: "
           "0.4 m)", "m", Range::positive())
      .add("max_goal_distance_m", p.max_goal_distance_m,
           "a route goes no further along its path; FUEL then replans (radius_far)", "m", Range::positive())
      .add("replan_interval_s", p.replan_interval_s,
           "replan after this long on a route, at its next waypoint (thresh_replan3)", "s", Range::positive())
      .add("replan_min_time_s", p.replan_min_time_s,
           "after this long on a route, replan once a cluster the map changed in lost min_view_finish_fraction of "
           "its cells (thresh_replan2)", "s", Range::nonNegative())
      .add("min_view_finish_fraction", p.min_view_finish_fraction, "see replan_min_time_s (min_view_finish_fraction)",
           "", Range::aboveUpTo(0.0, 1.0))
      .add("path_attempts", p.path_attempts,
           "clusters of the tour tried in order when no path reaches the chosen viewpoint", "", Range::atLeast(1))
      .add("scale_with_sensor_range", p.scale_with_sensor_range,
           "multiply the lengths above (cluster size, voxel, rings, distances, radius, grid step, goal distance) by the active "
           "sensor's fused range / reference_range_m, the minimum area by its square")
      .add("reference_range_m", p.reference_range_m,
           "the sensor range FUEL's lengths are made for (perception_utils/max_dist)", "m", Range::positive())
      .check([&p] {
        if (!(p.candidate_rmax_m >= p.candidate_rmin_m)) {
          throw std::invalid_argument("candidate_rmax_m (" + file_formats::formatNumber(p.candidate_rmax_m) +
                                      ") must be at least candidate_rmin_m (" +
                                      file_formats::formatNumber(p.candidate_rmin_m) + ")");
        }
      });
}


void bindConfig(ConfigSection& s, sim_world::SensorNoise& n) {
  s.add("range_sigma_m", n.range_sigma, "Gaussian range noise", "m", Range::nonNegative())
      .add("dropout", n.dropout, "probability a beam gives no measurement", "",
           Range::between(0.0, 1.0));
  renamedToNameTheirUnits(s, {{"range_sigma", "range_sigma_m"}});
}

namespace {
void bindMount(ConfigSection& s, sim_world::MountPose& m) {
  s.add("x_m", m.x, "forward offset", "m").add("y_m", m.y, "left offset", "m")
      .add("z_m", m.z, "up offset", "m").add("roll_rad", m.roll, "roll", "rad")
      .add("pitch_rad", m.pitch, "pitch", "rad").add("yaw_rad", m.yaw, "yaw", "rad");
  renamedToNameTheirUnits(s, {{"x", "x_m"}, {"y", "y_m"}, {"z", "z_m"}, {"roll", "roll_rad"}, {"pitch", "pitch_rad"}, {"yaw", "yaw_rad"}});
}
}  // namespace

namespace {
/// What every simulated sensor has: its ranges, rate, noise and mounting pose.
template <class SensorParams>
void bindSensorCommon(ConfigSection& s, SensorParams& p, const char* rate_doc) {
  s.add("min_range_m", p.min_range, "closer echoes are dropped", "m", Range::nonNegative())
      .add("max_range_m", p.max_range, "no return beyond", "m", Range::positive())
      .add("rate_hz", p.rate_hz, rate_doc, "Hz", Range::positive());
  bindConfig(s.section("noise", "range noise and dropouts"), p.noise);
  bindMount(s.section("mount", "pose on the vehicle (body frame: x forward, y left, z up)"), p.mount);
  renamedToNameTheirUnits(s, {{"min_range", "min_range_m"}, {"max_range", "max_range_m"}});
}
}  // namespace

void bindConfig(ConfigSection& s, sim_world::Hokuyo2DParams& p) {
  s.add("fov_deg", p.fov_deg, "fan opening", "deg", Range::aboveUpTo(0.0, 360.0))
      .add("beams", p.beams, "beams per sweep", "", Range::atLeast(1))
      .addChoice("motion", p.motion,
                 {{"fixed", sim_world::Hokuyo2DParams::Motion::Fixed},
                  {"rotating", sim_world::Hokuyo2DParams::Motion::Rotating},
                  {"nodding", sim_world::Hokuyo2DParams::Motion::Nodding}},
                 "mount: fixed facing down (push-broom), rotating or nodding")
      .add("motion_rate_hz", p.motion_rate_hz, "turns or nods per second", "Hz", Range::positive())
      .add("nod_amplitude_deg", p.nod_amplitude_deg, "nodding tilt either way", "deg",
           Range::nonNegative());
  bindSensorCommon(s, p, "sweeps per second");
}

void bindConfig(ConfigSection& s, sim_world::SpinningLidarParams& p) {
  s.add("channels", p.channels, "beams in elevation", "", Range::atLeast(1))
      .add("elevation_min_deg", p.elevation_min_deg, "lowest beam", "deg")
      .add("elevation_max_deg", p.elevation_max_deg, "highest beam", "deg")
      .add("azimuth_step_deg", p.azimuth_step_deg, "azimuth resolution", "deg", Range::positive());
  bindSensorCommon(s, p, "turns per second");
}

void bindConfig(ConfigSection& s, sim_world::DepthCameraParams& p) {
  s.add("hfov_deg", p.hfov_deg, "horizontal field of view", "deg", Range::aboveUpTo(0.0, 179.0))
      .add("vfov_deg", p.vfov_deg, "vertical field of view", "deg", Range::aboveUpTo(0.0, 179.0))
      .add("width", p.width, "pixels per row", "", Range::atLeast(1))
      .add("height", p.height, "pixel rows", "", Range::atLeast(1));
  bindSensorCommon(s, p, "frames per second");
}

namespace {
/// The preset's optics over the camera's fields, refused where a field was set otherwise too.
void bindCameraPreset(ConfigSection& s, sim_world::DepthCameraParams& camera, sim_world::DepthCameraPreset& preset) {
  using sim_world::DepthCameraPreset;
  s.addChoice("preset", preset,
              {{"custom", DepthCameraPreset::Custom},
               {"indoor_80x60", DepthCameraPreset::Indoor80x60},
               {"indoor_90x74", DepthCameraPreset::Indoor90x74}},
              "optics of an indoor planner's camera, over hfov_deg, vfov_deg, width, height and max_range_m "
              "(leave those out): indoor_80x60 = 80 x 60 deg to 4.5 m (FUEL's), indoor_90x74 = 90 x 73.7 deg "
              "to 5 m; custom = the keys as given")
      .check([&camera, &preset] {
        const sim_world::DepthCameraParams defaults, with = sim_world::withPreset(camera, preset);
        const auto clash = [&](const char* key, double given, double preset_value, double default_value) {
          if (given != preset_value && given != default_value)
            throw std::invalid_argument(std::string(key) + " (" + file_formats::formatNumber(given) +
                                        ") is set beside preset, which sets it to " +
                                        file_formats::formatNumber(preset_value) + ": give one or the other");
        };
        clash("hfov_deg", camera.hfov_deg, with.hfov_deg, defaults.hfov_deg);
        clash("vfov_deg", camera.vfov_deg, with.vfov_deg, defaults.vfov_deg);
        clash("width", camera.width, with.width, defaults.width);
        clash("height", camera.height, with.height, defaults.height);
        clash("max_range_m", camera.max_range, with.max_range, defaults.max_range);
        camera = with;
      });
}
}  // namespace

void bindConfig(ConfigSection& s, sim_world::WorldSettings& w) {
  using sim_world::UpAxis;
  s.addChoice("up_axis", w.up_axis,
              {{"+z", UpAxis::PlusZ}, {"z", UpAxis::PlusZ}, {"-z", UpAxis::MinusZ}, {"+y", UpAxis::PlusY},
               {"y", UpAxis::PlusY}, {"-y", UpAxis::MinusY}, {"+x", UpAxis::PlusX}, {"x", UpAxis::PlusX},
               {"-x", UpAxis::MinusX}},
              "world files: the file's axis that points up (it becomes +z)")
      .addChoice("units", w.units,
                 {{"m", sim_world::LengthUnit::Metre}, {"cm", sim_world::LengthUnit::Centimetre},
                  {"mm", sim_world::LengthUnit::Millimetre}},
                 "world files: the unit of the file's coordinates")
      .add("scale", w.scale, "world files: a further factor on every coordinate, after units", "",
           Range::positive())
      .add("box_min_m", w.box_min,
           "world files: the mission box's lowest corner (in the world's frame: after up_axis, units, scale); "
           "~ = the mesh's bounds with box_margin_m around and above, the floor on its lowest point",
           "m")
      .add("box_max_m", w.box_max, "world files: the mission box's highest corner; ~ = derived, as box_min_m", "m")
      .add("box_margin_m", w.box_margin_m, "world files: the derived box's margin around and above the mesh", "m",
           Range::nonNegative())
      .add("home_m", w.home,
           "where the mission takes off and lands, on the ground; ~ = the world's own (world files: the free "
           "spot nearest the box's min + 4 m corner)",
           "m")
      .add("floor", w.floor, "world files: add a ground slab whose top is the box floor (meshes without ground)")
      .add("home_search_radius_m", w.home_search_radius_m,
           "a home where the vehicle does not fit moves to the nearest free start this close, else the run is "
           "refused; 0 = never moved",
           "m", Range::nonNegative())
      .add("cloud_voxel_m", w.cloud_voxel_m,
           "point-cloud worlds (.pcd, .ply without faces): each occupied voxel of this edge becomes a solid cube",
           "m", Range::atLeast(0.001))
      .check([&w] { w.validate(); });
}

void bindConfig(ConfigSection& s, sim_world::VehicleParams& p) {
  s.add("sample_dt_s", p.sample_dt, "spacing of the simulated trajectory's knots", "s",
        Range::positive())
      .add("position_noise_m", p.position_noise, "localisation error per axis (std. dev.)", "m",
           Range::nonNegative())
      .add("yaw_noise_rad", p.yaw_noise, "heading error (std. dev.)", "rad", Range::nonNegative())
      .add("noise_correlation_time_s", p.noise_correlation_time,
           "the error drifts as a Gauss-Markov process of this time constant", "s",
           Range::positive());
  renamedToNameTheirUnits(s, {{"sample_dt", "sample_dt_s"}, {"position_noise", "position_noise_m"}, {"yaw_noise", "yaw_noise_rad"}, {"noise_correlation_time", "noise_correlation_time_s"}});
}

void bindConfig(ConfigSection& s, sim_world::CoverageParams& p) {
  s.add("samples_per_m2", p.samples_per_m2, "ground-truth surface samples per m^2", "1/m^2",
        Range::positive())
      .add("tau_m", p.tau, "a sample counts as seen once an observed point is this close", "m",
           Range::positive())
      .add("voxel_size_m", p.voxel_size, "edge of the volumetric ground-truth voxels", "m",
           Range::positive())
      .add("seed", p.seed, "draws the surface samples");
  renamedToNameTheirUnits(s, {{"tau", "tau_m"}, {"voxel_size", "voxel_size_m"}});
}

ConfigSection missionConfigSection(MissionConfig& c) {
  ConfigSection root;
  bindConfig(root.section("mission", "the closed exploration loop: budget, stop rules, start"),
             c.mission);
  bindConfig(root.section("loop", "how the closed loop simulates and checks"), c.loop);
  bindConfig(root.section("planning", "paths, timing and ordering of the NBVs"), c.planning);
  bindConfig(root.section("mapping", "the occupancy map and clouds"), c.map);
  bindConfig(root.section("vehicle", "the vehicle's collision volume"), c.vehicle);
  bindConfig(root.section("particle", "the particle NBV strategy (--planner particle)"), c.particle);
  bindConfig(root.section("frontier", "the frontier baseline (--planner frontier)"), c.frontier);
  bindConfig(root.section("nbvp", "the receding-horizon NBV baseline (--planner nbvp)"), c.nbvp);
  bindConfig(root.section("fuel", "FUEL, frontier clusters and a global tour (--planner fuel)"), c.fuel);
  ConfigSection& sensors = root.section("sensors", "the simulated scanners (mission.sensor picks one)");
  bindConfig(sensors.section("hokuyo2d", "2-D laser fan under the vehicle (the paper's)"), c.hokuyo);
  bindConfig(sensors.section("lidar3d", "16-beam spinning LIDAR"), c.lidar);
  ConfigSection& camera = sensors.section("depth_camera", "depth camera");
  bindConfig(camera, c.camera);
  bindCameraPreset(camera, c.camera, c.camera_preset);
  bindConfig(root.section("localisation", "the simulated vehicle's pose error"), c.localisation);
  bindConfig(root.section("coverage", "how coverage is measured against ground truth"), c.coverage);
  bindConfig(root.section("export", "flight-controller missions of `nbv plan`"), c.flight_export);
  bindConfig(root.section("world", "the world flown in: how a world file is read, its box and the home"),
             c.world);
  return root;
}

MissionConfig withRunSeed(MissionConfig config) {
  config.particle.simulation.seed = config.mission.seed;
  config.planning.seed = static_cast<std::uint32_t>(config.mission.seed);
  return config;
}

MissionConfig loadMissionConfig(const std::filesystem::path& file, MissionConfig base) {
  missionConfigSection(base).loadFile(file);
  return base;
}

std::string defaultMissionConfigYaml() {
  MissionConfig defaults;
  return missionConfigSection(defaults).dump(
      "nbv mission configuration (nbv explore --config FILE).\n"
      "Every key is optional: the values below are the defaults. Units in brackets.");
}

}  // namespace config
