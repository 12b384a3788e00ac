#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>

#include "config/config_section.hpp"
#include "config/export_options.hpp"
#include "mapping/collision_model.hpp"
#include "mapping/map_params.hpp"
#include "nbv/params.hpp"
#include "planning/planning_params.hpp"
#include "sim_world/coverage.hpp"
#include "sim_world/sensor.hpp"
#include "sim_world/vehicle.hpp"
#include "sim_world/world_settings.hpp"

/// The mission YAML (`nbv explore --config FILE`): one file with a section per module,
/// embedded defaults, every key documented (print them with defaultMissionConfigYaml()).
namespace config {

/// The simulated scanner carried by the vehicle.
enum class SensorKind {
  Hokuyo2D,     ///< a planar scanner facing down under the vehicle, as in the paper
  Lidar3D,      ///< a spinning multi-beam LIDAR
  DepthCamera,  ///< a forward-looking depth camera
};

/// The closed loop's own parameters: when to stop, where to start.
struct MissionParams {
  double flight_time_budget_s = 900.0;  ///< battery: take-off to landing, s (15 min, the paper's)
  double reserve_s = 60.0;              ///< kept back beyond the flight home, s; < budget
  /// Batteries the mission may fly, one sortie each: when the budget rule leaves only the way
  /// home, the vehicle lands at home, its battery is swapped (battery_swap_s on the ground),
  /// and it takes off again and goes on exploring, while batteries are left. 1 = one flight.
  int batteries = 1;
  double battery_swap_s = 300.0;  ///< on the ground at home between two sorties, s (mission time, not flight time)
  double takeoff_altitude_m = 25.0;     ///< climb above home before the initial scan (capped below the box top), m
  double coverage_target = 0.95;        ///< surface coverage that ends the mission, (0, 1]
  double min_gain_threshold = 10.0;     ///< ends when no NBV gains more, particles
  int max_rounds = 1000;                ///< planning rounds before the mission ends (the budget ends most)
  SensorKind sensor = SensorKind::Hokuyo2D;
  /// The run's seed: the procedural world, the sensor's noise, the vehicle's pose error, the
  /// particle simulation (nbv::SimulationParams::seed) and the path planner
  /// (planning::PlanningParams::seed) derive from it, set where a run starts (withRunSeed());
  /// the coverage samples do not (coverage.seed), so that every seed is measured alike.
  std::uint64_t seed = 1;
};

/// How the closed loop simulates and checks (section `loop`).
struct LoopParams {
  double scan_batch_s = 0.25;          ///< sweeps gathered per map insertion, s
  double revalidate_interval_s = 1.0;  ///< the rest of the route is re-checked this often, s
  double coverage_interval_s = 2.0;    ///< surface coverage sampled this often, s
  double volume_interval_s = 10.0;     ///< volumetric coverage sampled this often, s
  double free_bubble_radius_m = 1.5;   ///< unknown space this close to home (then the top of the climb) is free, m
  double retrace_step_m = 5.0;         ///< retracing home, a path is tried this often, m
  double home_path_factor = 1.5;       ///< the way home is taken as this times the straight line
  /// Farther than this from home, the path home is planned at the top of every round, and the
  /// budget rule takes its flight time where it exceeds the straight-line rule's (streets
  /// home in a town are longer than 1.5 times the straight line: a survey-scale flight spent
  /// its reserve and 13 s more). Beyond the paper's 64 m box, so that its flights are as
  /// before. m; 0 = never.
  double way_home_check_m = 100.0;
  double escape_radius_m = 3.0;        ///< how far the vehicle may move to leave space seen late, m
  int max_empty_rounds = 2;            ///< rounds in a row with nowhere to go that end the mission
  double checkpoint_interval_s = 30.0; ///< mission time between checkpoints (`nbv explore --resume`), s; 0 = none
  /// The next round is computed while the vehicle flies the end of its route, from where the
  /// route ends, beginning when the rest of the route takes this times the last round's
  /// compute time; the vehicle then waits only for what the round has left. 0 = each round
  /// is computed at the route's end, the vehicle hovering.
  double plan_ahead_factor = 1.5;
};

/// Where an NBV's view position stands (ParticleStrategyParams::nbv_view).
enum class NbvView {
  Above,   ///< the generator's: view_lift_m above the gap, set back toward the vehicle
  Beside,  ///< as a frontier goal's: frontier_goal_standoff_m out on the gap's free side, facing it
};

/// The particle NBVs of Adler et al., with the frontier strategy as a fallback for regions
/// the cloud has no points of yet (particles can only find gaps in what was scanned).
struct ParticleStrategyParams {
  nbv::Backend backend = nbv::Backend::Auto;
  /// nbv's defaults, but a round's simulation ends after 0.8 s of wall time with the ranking
  /// it has, so that a CPU round with its colliders and route stays near 1 s (it runs while
  /// the vehicle flies the end of its route), and after 1000 steps, where the paper's ranking
  /// is stable (Fig. 7). Only the GPU gets that far: 25 flights on an H100 with 1000 steps
  /// covered as much as with 2000 (91.2 against 90.0 %, 95 % reached in 11 against 8) in
  /// rounds 13 ms shorter (docs/history.md). The CPU stops at 150-220 steps.
  nbv::SimulationParams simulation = [] {
    nbv::SimulationParams p;
    p.max_time_ms = 800.0;
    p.max_steps = 1000;
    return p;
  }();
  /// The particle NBVs as goals. false: no round flies to one and the simulation is not run
  /// (nothing would read it: its compute is what the NBVs cost, so an ablation without them
  /// saves it too); the frontier goals and the fallback fly alone. With frontier_goals 0 as
  /// well, every round is the frontier fallback's (the frontier baseline's rule, with this
  /// strategy's turn on arrival). An ablation switch (scripts/ablation.sh); to keep the
  /// simulation running without its goals, raise mission.min_gain_threshold instead.
  bool nbv_goals = true;
  bool frontier_fallback = true;  ///< fly to frontiers when no NBV is worth it
  /// A receding horizon: the route is flown up to its route_nbvs-th NBV, then the next round
  /// plans from there with what was seen on the way (gaps seen in passing are not flown to
  /// again). The tour beyond is ordered but not path-planned (planning::PlanningParams::
  /// flown_nbvs). 0 = the whole route.
  int route_nbvs = 1;
  /// Each route ends with a turn in place through this angle at its goal (every strategy has
  /// one; the loop appends it). The downward fan sees one line while the vehicle hovers, so a
  /// view position shows what its view gain counts (the unknown all around it) only if the
  /// vehicle turns there: half a turn sweeps the 270 deg fan over everything below the
  /// horizontal. deg; 0 = no turn.
  double view_sweep_deg = 180.0;
  /// That turn is swept while the last segment of the route arrives, as far as the segment has
  /// time to spare beyond its own turn, and only the rest in place: the fan sweeps the goal's
  /// surroundings from the last metres of the approach, and the hover is saved.
  bool view_sweep_on_arrival = true;
  /// A gap within this distance of one already flown to is not flown to again: a gap the
  /// scanner cannot close from its view position (ground hidden under an overhang) would
  /// otherwise draw the vehicle back every round. m; 0 = no memory.
  double visited_gap_radius_m = 3.0;
  /// A goal the route found no path to is left out of this many rounds after (its gap, and
  /// those within visited_gap_radius_m): each try costs the planner's whole time budget for
  /// every view position tried, and a pocket the map closes off stays closed for a while.
  /// So does a frontier cell that gave no goal (no view position, too little unknown in
  /// view): its cube then offers its next cell, not the same one every round. 0 = tried
  /// every round.
  int unreachable_rest_rounds = 5;
  /// An NBV whose view position sees fewer unknown cells than this (counted as nbvp counts a
  /// node's gain: view_gain_rays rays out to view_gain_range_m) is not flown to: the particles
  /// still pass through a gap whose ground the scanner has already seen all it can of.
  /// cells; 0 = no check.
  double min_unknown_in_view = 20.0;
  /// What the route weighs an NBV by: the particles through its gap (the paper's gain), or the
  /// unknown cells its view position sees (with gain_rate_drop_ratio > 0, NBVs whose gain per
  /// second of detour is too low are then dropped by what they would show).
  bool route_by_unknown_in_view = true;
  /// planning.gain_rate_drop_ratio for this strategy's routes (planning's own is `nbv plan`'s,
  /// whose tours weigh NBVs by particles): a goal is dropped when the tour's gain per second
  /// rises by more than this ratio without it. 0 = every reachable goal is kept.
  double gain_rate_drop_ratio = 0.5;
  /// planning.first_goal_by_gain_rate for this strategy's routes: the horizon flies the
  /// route's first goal and plans again, so the first should be the goal that pays most for
  /// its leg, not the start of the shortest tour.
  bool first_goal_by_gain_rate = true;
  /// Frontier information beside the particles (needs route_by_unknown_in_view): each round
  /// this many frontier cells spread over the map (one per cube of frontier_goal_spacing_m,
  /// the nearest first) join the NBVs as goals, weighed alike by the unknown cells their
  /// views see. The particles find gaps in the cloud; a region that has no points yet has no
  /// gap. 0 = none (frontiers only as the fallback). 24 goals in 8 m cubes rather than 12 in
  /// 16 m: a region's late remnants (trunks in a dense stand, walls in a narrow strip) each
  /// get a goal near them; on the GPU the particle planner's T95 fell to 0.64x the best
  /// baseline's on forest and 0.56x on urban, from 0.74x and 0.70x (docs/history.md).
  int frontier_goals = 24;
  /// The particles weigh the goals (needs route_by_unknown_in_view): each goal's unknown in
  /// view times 1 + gap_weight x the share of the round's particle gain (gaps not left out)
  /// through gaps its view sees (within view_gain_range_m, in line of sight). The unknown
  /// count weighs unknown air and unseen surface alike; the particles fall where the cloud's
  /// surface is missing. Late in a flight (issue 35's digest) the surface a round showed rose
  /// with the particle share near its goal, early it fell: see gap_weight_max_unknown. 0 = the
  /// unknown alone.
  double gap_weight = 0.0;
  /// gap_weight applies only in rounds whose frontier goals all see fewer unknown cells than
  /// this: the late phase, when the frontier's remnants are small and many and the particles
  /// rank the gaps by what is missing (the paper's strength). cells; 0 = every round.
  double gap_weight_max_unknown = 0.0;
  /// The late phase (issue 35): the simulation runs, and its NBVs join the goals, only in rounds
  /// after one whose frontier goals all saw fewer unknown cells than this (or gave none). Early
  /// on a frontier goal's view sees over 1000 unknown cells, an NBV's a quarter to three fifths
  /// of that, and the route flew to an NBV in 1 % of rounds: the simulation's 0.8 s of CPU
  /// (40-54 ms on an H100) bought nothing there. Late (>= 90 % of the surface seen, the best
  /// frontier goal's view showing 233 cells, median) goals near the particles' gaps showed 1.4x
  /// the surface of others. The decision is the previous round's, so that the frontier goals are
  /// still made beside the simulation; the first round flies the frontier goals alone. Applies
  /// only with frontier_goals > 0 (without them nothing tells the phase: every round simulates).
  /// cells; 0 = every round (the paper's loop).
  double simulate_below_unknown = 400.0;
  /// In those rounds the particles are poured only over the frontier's remnants: the previous
  /// round's frontier goals (cells and view positions) in x and y, widened by this on every
  /// side, within the box and its whole height, at the box's particle density (simulation.
  /// particle_count per the box's floor area, at least pour_min_particles): fewer particles,
  /// so more steps a round, where the unknown is. The particles pour afresh when that region
  /// leaves the one poured over or shrinks below half its area. m; 0 = over the whole box.
  double pour_margin_m = 0.0;
  /// Where an NBV's view stands. The generator's (above) is view_lift_m over the gap: the
  /// fan, turning there, sees the gap from above at 4 m, and an NBV's view showed a quarter to
  /// three fifths of the unknown a frontier goal's does (issue 35). Beside: the gap is viewed
  /// as a frontier cell is, from frontier_goal_standoff_m out on its free side (away from the
  /// unknown it borders), the free position nearest there that sees it, facing it, so that the
  /// sweep crosses the gap's unseen side at working range; where there is none, from above.
  NbvView nbv_view = NbvView::Above;
  std::uint32_t pour_min_particles = 1024;  ///< fewest particles poured over a sub-box (pour_margin_m)
  double frontier_goal_spacing_m = 8.0;  ///< edge of the cubes frontier goals are spread over, m
  /// A frontier goal is seen from this far out on its cell's free side (away from the unknown
  /// it borders), where there is room: the position nearest the cell hugs the unseen wall,
  /// and the fan turning there sweeps a narrow band of it. m; 0 = nearest the cell.
  double frontier_goal_standoff_m = 3.0;
  int view_gain_rays = 128;         ///< rays cast from a view position to count unknown cells
  double view_gain_range_m = 10.0;  ///< unknown cells further than this are not counted, m
  /// Rays that count a view's unknown rise no higher than this above the horizontal: a
  /// scanner facing down sees nothing above it, and the unknown sky over the flown region is
  /// no gain. deg; 90 = the whole sphere (as nbvp counts).
  double view_gain_max_elevation_deg = 0.0;
  /// Fault injection: at this round (1 = the first) the backend fails as a GPU that drops out
  /// mid-run would; the strategy falls back to the CPU backend and carries on. 0 = never.
  int inject_backend_failure_round = 0;
};

/// Yamauchi's frontier strategy: fly to the nearest reachable frontier cluster.
struct FrontierStrategyParams {
  mapping::FrontierParams frontiers;
  int max_candidates = 8;      ///< frontier cells tried, nearest first, before giving up
  double goal_radius_m = 4.0;  ///< free view positions are searched this far from a frontier cell, m
  double min_goal_distance_m = 4.0;  ///< frontier cells closer to the vehicle are not goals, m
  int goal_candidates = 6;     ///< view positions tried per cluster
  /// A frontier cell within goal_radius_m of this many cells flown to before is not a goal
  /// again: their views did not show it (below the sensor's fan, behind a thin structure), and
  /// a memoryless nearest-frontier rule would fly back and forth between them. 0: no memory.
  int max_visits = 1;
  /// The turn in place at each frontier reached (as ParticleStrategyParams::view_sweep_deg):
  /// Yamauchi's robot swept its sensors round on arrival. deg; 0 = none.
  double view_sweep_deg = 180.0;
};

/// Bircher et al.'s receding-horizon NBV planner: an RRT in known free space over the box,
/// each node's gain the unknown cells its sensor would see, summed along a branch with
/// exp(-lambda * distance); the vehicle flies the first edge of the best branch, then plans
/// again. As in their code, the tree is sampled over the whole box and keeps growing while no
/// node sees min_gain unknown cells, so that a vehicle whose surroundings are all known is led
/// on to the unknown further away instead of ending the mission there.
struct NbvpStrategyParams {
  int tree_nodes = 40;        ///< RRT nodes grown each round before the best branch is chosen
  int max_tree_nodes = 200;   ///< the tree grows on to this many while no node sees min_gain
  double max_edge_m = 4.0;    ///< RRT steering step, m
  double lambda = 0.5;        ///< distance discount of the gain, 1/m (Bircher: 0.5)
  double gain_range_m = 10.0; ///< unknown cells further than this are not counted, m
  int gain_rays = 128;        ///< rays cast per node to count unknown cells
  double min_gain = 20.0;     ///< exploration ends when no node of the grown tree sees more, cells
  /// The turn in place after each edge flown (as ParticleStrategyParams::view_sweep_deg).
  /// Bircher et al. fly the edge with the yaw of its node and turn no further. deg; 0 = none.
  double view_sweep_deg = 0.0;
};

/// FUEL (Zhou et al., RA-L 2021; HKUST-Aerial-Robotics/FUEL): frontier clusters kept across
/// map updates, viewpoints on rings around each, an open ATSP over the clusters' best
/// viewpoints, a local refinement over the next few clusters' top viewpoints, and frequent
/// replanning. Defaults are FUEL's own, from its exploration_manager/launch/algorithm.xml
/// (`frontier/*`, `exploration/*`, `fsm/*`) and its C++ sources where named; the few that are
/// ours say so.
///
/// FUEL's lengths are those of its 4.5 m depth camera on a 0.1 m map. With
/// scale_with_sensor_range they are multiplied by (the active sensor's range fused into the
/// map) / reference_range_m, and cluster_min_area_m2 by that square: with the paper's camera
/// (bench/explore_fuel.yaml) they are FUEL's values exactly; with the default mission's 30 m
/// scanner the clusters, rings and horizons grow with the range the vehicle sees to. Counts
/// (cells seen, viewpoints, clusters refined) and times stay as they are.
struct FuelStrategyParams {
  // ---- frontier clusters (frontier/*)
  /// Clusters of this area or less are dropped: cluster_min 100 cells of FUEL's 0.1 m map, m^2
  /// (divided by the map's cell area).
  double cluster_min_area_m2 = 1.0;
  /// A cluster reaching farther than this from its centroid in x-y is split along its
  /// principal axis (cluster_size_xy), m.
  double cluster_size_xy_m = 2.0;
  /// Voxel of a cluster's down-sampled cells, which viewpoints are judged by (down_sample 3
  /// cells of 0.1 m), m.
  double downsample_voxel_m = 0.3;
  /// Frontier cells lower than this above the box's floor are ground noise (FUEL's
  /// expandFrontier drops cells below 0.4 m), m. Not scaled.
  double min_frontier_height_m = 0.4;

  // ---- viewpoints (frontier/candidate_*, min_visib_num)
  double candidate_rmin_m = 1.5;    ///< innermost ring around a cluster's centroid, m
  double candidate_rmax_m = 2.5;    ///< outermost ring, m
  int candidate_rnum = 3;           ///< ring spacing (rmax - rmin) / rnum: rnum + 1 rings
  double candidate_dphi_deg = 15.0; ///< spacing of the samples around a ring, deg
  /// A sample is a viewpoint when the sensor there sees more of the cluster's down-sampled
  /// cells than this (min_visib_num), cells.
  int min_visible_cells = 15;
  /// A cluster's top viewpoint is its best one at least this far from the vehicle
  /// (min_candidate_dist), m.
  double min_candidate_dist_m = 0.75;

  // ---- tour, refinement and cost (exploration/*)
  bool refine_local = true;       ///< refine the next clusters' viewpoints (refine_local)
  int refined_num = 7;            ///< at most this many clusters of the tour are refined (refined_num)
  /// Refinement stops after the first cluster whose top viewpoint lies farther than this from
  /// the vehicle, once two are in (refined_radius), m.
  double refined_radius_m = 5.0;
  int top_view_num = 15;          ///< viewpoints per refined cluster at most (top_view_num)
  /// A refined cluster's viewpoints see more than this share of its best one's cells (max_decay).
  double max_decay = 0.8;
  /// The motion-consistency weight: w_dir times the angle between the vehicle's motion and
  /// its first leg is added to that leg's travel time (w_dir), s/rad.
  double w_dir = 1.5;
  /// A leg whose straight line is blocked and for which no way was found is costed as this
  /// long (ViewNode::searchPath's fallback), m. Not scaled.
  double blocked_length_m = 1000.0;
  /// A leg whose straight line is blocked is costed by the shortest way through the known free
  /// space on a grid of this step (FUEL's A* in ViewNode::searchPath: 0.4 m), m.
  double cost_grid_step_m = 0.4;

  // ---- replanning (fsm/*, FastExplorationManager::planExploreMotion)
  /// A route is planned no further than this along its path: beyond it FUEL flies to an
  /// intermediate goal and replans (radius_far), m.
  double max_goal_distance_m = 5.0;
  /// Replan after this long on a route (thresh_replan3), s. Our vehicle stops at every
  /// waypoint: the loop ends the route at its next waypoint and plans from there.
  double replan_interval_s = 1.5;
  /// After this long on a route, replan once a cluster the map changed in has lost
  /// min_view_finish_fraction of its cells (thresh_replan2), s.
  double replan_min_time_s = 0.5;
  /// See replan_min_time_s (min_view_finish_fraction), (0, 1].
  double min_view_finish_fraction = 0.2;
  /// Ours: clusters of the tour tried in order when no path reaches the chosen viewpoint.
  int path_attempts = 3;

  // ---- sensor
  bool scale_with_sensor_range = true;  ///< see above
  /// The range FUEL's lengths are made for: its camera's (perception_utils/max_dist), m.
  double reference_range_m = 4.5;

  /// These parameters with every length multiplied by `factor` (areas by its square).
  FuelStrategyParams scaled(double factor) const {
    FuelStrategyParams p = *this;
    for (double* length : {&p.cluster_size_xy_m, &p.downsample_voxel_m, &p.candidate_rmin_m, &p.candidate_rmax_m,
                           &p.min_candidate_dist_m, &p.refined_radius_m, &p.max_goal_distance_m, &p.cost_grid_step_m})
      *length *= factor;
    p.cluster_min_area_m2 *= factor * factor;
    return p;
  }
};

/// Every module's parameters, as one mission YAML holds them.
struct MissionConfig {
  MissionParams mission;               ///< section `mission`
  LoopParams loop;                     ///< section `loop`
  planning::PlanningParams planning;   ///< section `planning` (limits: `planning.flight`)
  mapping::MapParams map;              ///< section `mapping`
  mapping::VehicleShape vehicle;       ///< section `vehicle`
  ParticleStrategyParams particle;     ///< section `particle` (nbv: `particle.simulation`)
  FrontierStrategyParams frontier;     ///< section `frontier`
  NbvpStrategyParams nbvp;             ///< section `nbvp`
  FuelStrategyParams fuel;             ///< section `fuel`
  sim_world::Hokuyo2DParams hokuyo;    ///< section `sensors.hokuyo2d`
  sim_world::SpinningLidarParams lidar;  ///< section `sensors.lidar3d`
  sim_world::DepthCameraParams camera;   ///< section `sensors.depth_camera`
  /// `sensors.depth_camera.preset`: applied over `camera` when the YAML is loaded.
  sim_world::DepthCameraPreset camera_preset = sim_world::DepthCameraPreset::Custom;
  sim_world::VehicleParams localisation;  ///< section `localisation` (its limits: planning.flight)
  sim_world::CoverageParams coverage;  ///< section `coverage`
  ExportOptions flight_export;         ///< section `export` (`nbv plan`'s flight-controller files)
  sim_world::WorldSettings world;      ///< section `world` (world files, the home; mission/world_loading.hpp)
};

/// Registers a struct's fields into a section (one binder per parameter struct).
void bindConfig(ConfigSection& section, MissionParams& params);
void bindConfig(ConfigSection& section, planning::FlightLimits& limits);
void bindConfig(ConfigSection& section, LoopParams& params);
void bindConfig(ConfigSection& section, planning::PlanningParams& params);
void bindConfig(ConfigSection& section, mapping::MapParams& params);
void bindConfig(ConfigSection& section, mapping::VehicleShape& shape);
void bindConfig(ConfigSection& section, nbv::SimulationParams& params);
void bindConfig(ConfigSection& section, ParticleStrategyParams& params);
void bindConfig(ConfigSection& section, FrontierStrategyParams& params);
void bindConfig(ConfigSection& section, NbvpStrategyParams& params);
void bindConfig(ConfigSection& section, FuelStrategyParams& params);
void bindConfig(ConfigSection& section, sim_world::SensorNoise& noise);
void bindConfig(ConfigSection& section, sim_world::Hokuyo2DParams& params);
void bindConfig(ConfigSection& section, sim_world::SpinningLidarParams& params);
void bindConfig(ConfigSection& section, sim_world::DepthCameraParams& params);
void bindConfig(ConfigSection& section, sim_world::VehicleParams& params);
void bindConfig(ConfigSection& section, sim_world::CoverageParams& params);
void bindConfig(ConfigSection& section, ExportOptions& options);
void bindConfig(ConfigSection& section, sim_world::WorldSettings& settings);

/// The whole mission YAML's layout, bound to `config`.
ConfigSection missionConfigSection(MissionConfig& config);

/// `config` with the particle simulation's and the path planner's seeds set from
/// mission.seed: what a run (the closed loop, `nbv plan`) is given.
MissionConfig withRunSeed(MissionConfig config);

/// `base` (the defaults unless given) overridden by `file` (see ConfigSection::loadFile for
/// the errors).
MissionConfig loadMissionConfig(const std::filesystem::path& file, MissionConfig base = {});

/// Every key with its documentation, unit, range and default value, as loadable YAML.
std::string defaultMissionConfigYaml();

}  // namespace config
