#pragma once
// Parameters of the particle NBV simulation (Adler et al., sections IV-V): one plain struct of
// numbers and enums, SI units, defaults at the paper's scale (box 64^3 m, r = 0.25 m, 16k
// particles). The mission YAML loads it field by field.
#include <Eigen/Core>
#include <cstdint>

namespace nbv {

/// Where the simulation runs. Auto picks CUDA when a device answers, else the CPU.
enum class Backend { Auto, Cpu, Cuda };

/// Order of the spatial-hash cells: linear (x fastest) or Morton (Z-order, the paper's
/// outlook). Both are measured in docs/history.md; Linear is the default.
enum class CellOrder { Linear, Morton };

/// Axis-aligned bounding box b: holds the vehicle and the region to map, m.
struct Box {
  Eigen::Vector3f min = Eigen::Vector3f::Zero();
  Eigen::Vector3f max = Eigen::Vector3f::Zero();
};

struct SimulationParams {
  // --- particles --------------------------------------------------------------------------
  float particle_radius = 0.25f;       ///< r, m
  std::uint32_t particle_count = 16384;  ///< N_P
  float spawn_speed = 0.5f;            ///< speed of the random velocity given at (re)spawn, m/s
  // --- colliders --------------------------------------------------------------------------
  float collider_radius = 0.1f;        ///< radius given to each collider point, m
  /// Downsampling distance d: a point closer than d to a kept collider is dropped. Must be
  /// < 2r; 0 means "auto": 2r - 2*max_displacement (the safety margin against tunnelling).
  float collider_min_distance = 0.0f;
  /// Store collider positions in binary16 relative to b's centre (8 instead of 16 bytes;
  /// about 1.6 cm resolution for a 64 m box). Measured in docs/history.md.
  bool half_precision_colliders = false;
  // --- DEM contact (accelerations per unit mass, so forces scale with the timestep) --------
  float spring = 2000.0f;              ///< normal stiffness, 1/s^2 (per m of overlap)
  float particle_damping = 3.0f;       ///< relative-velocity damping against particles, 1/s
  float collider_damping = 10.0f;      ///< relative-velocity damping against colliders, 1/s
  float shear = 0.0f;                  ///< tangential damping, 1/s
  float attraction = 0.0f;             ///< attraction along the contact, 1/s^2
  // --- integration ------------------------------------------------------------------------
  float timestep = 0.01f;              ///< dt, s
  float gravity = 9.81f;               ///< magnitude along -z, m/s^2
  float global_damping = 1.0f;         ///< velocity decay rate, 1/s (v *= exp(-rate*dt))
  float wall_restitution = 0.5f;       ///< fraction of velocity kept (reversed) at box walls
  /// Largest displacement per step as a fraction of r: no particle tunnels through colliders.
  float max_displacement_fraction = 0.25f;
  // --- free fall (the paper pours from the top of b and counts at its floor; where no
  // collider is near, a fall changes no contact, so it is skipped) --------------------------
  /// Particles are poured free_fall_clearance above the highest collider within
  /// free_fall_reach of their column (not at b's top), and one below the lowest of them (or
  /// with none near) has passed the cloud and counts as reaching the floor. false: the
  /// paper's whole fall, from b's top to its floor.
  bool skip_free_fall = true;
  float free_fall_clearance = 2.0f;    ///< height kept above (below) the highest (lowest) collider, m; >= 4r
  float free_fall_reach = 2.0f;        ///< horizontal radius over which a column's colliders count, m
  // --- grids ------------------------------------------------------------------------------
  float hash_cell_size = 0.0f;         ///< spatial-hash cell edge, m; >= 2r; 0 = 2r
  CellOrder cell_order = CellOrder::Linear;
  /// Up to this many particles the CUDA backend finds neighbours through fixed-capacity cell
  /// lists filled by atomics instead of sorting every step (a sort of few keys costs more
  /// in passes than in work; measured in docs/history.md); 0 = always sort. The CPU sorts.
  std::uint32_t cell_list_max_particles = 65536;
  /// GPU threads that share one particle's contact search on the cell-list path (they split
  /// its neighbour cells and sum over a warp shuffle): 1, 2, 4, 8, 16 or 32; 0 = the most
  /// whose threads the device holds at once, so that a step runs in one wave. On an H100, 0
  /// chose the fastest of the six at 1k-64k particles (32, 32, 8, 2; docs/history.md).
  /// The sort path runs one thread per particle.
  std::uint32_t lanes_per_particle = 0;
  float gain_cell_horizontal = 0.5f;   ///< information-gain cell edge in x and y, m
  float gain_cell_vertical = 1.0f;     ///< information-gain cell edge in z, m
  // --- termination (paper Fig. 7: the normalised ranking is stable between 700 and 1000) ---
  std::uint32_t max_steps = 2000;      ///< step budget per run()
  double max_time_ms = 0.0;            ///< wall-time budget per run(), ms; 0 = none
  std::uint32_t check_interval = 100;  ///< steps between convergence checks (GPU syncs here)
  std::uint32_t min_gain_events = 100; ///< floor hits (with a contact) before it may converge
  float convergence_tolerance = 0.1f;  ///< largest change of a normalised gain between checks
  std::uint32_t stable_checks = 2;     ///< consecutive stable checks that mean "converged"
  /// > 0: each run (in a tiled box, each tile's) gets its step budget from its box instead of
  /// max_time_ms, the same on any machine: fall_steps_factor times the steps a particle
  /// poured at rest needs to fall the box's drop (fallSteps: gravity, global damping and the
  /// displacement cap as a step applies them), at least min_fall_steps, at most max_steps. The
  /// drop is from where a particle is poured to where it counts, the 90th percentile over
  /// the columns with colliders near (b's height where skip_free_fall is off): what most of
  /// the box's particles must fall before any can count at a gap, and a second fall for the
  /// counts to build. 0 = off (the closed loop's rounds keep max_time_ms; `nbv plan` uses
  /// kPlanFallStepsFactor where this is 0).
  float fall_steps_factor = 0.f;
  std::uint32_t min_fall_steps = 200;  ///< floor of that budget: two convergence checks at the default interval
  /// false: floor hits in a column outside the colliders' footprint (reached from b's side
  /// through columns without a collider, and the column beside those) count for no gap: where a
  /// recorded cloud simply ends, particles pour off its edge (`nbv plan`). true: they count
  /// (the closed loop: an edge of the map is space not yet seen).
  bool count_open_edges = true;
  /// `nbv plan` refuses, before it builds the map, a plan whose least particle work exceeds
  /// this many particle-steps per CPU thread: tiles x particles a tile x the least steps its
  /// budget allows (min_fall_steps with fall_steps_factor; max_steps without max_time_ms;
  /// else one step). 2·10^9: some 9 minutes of one core at the 0.27 µs a particle-step took
  /// on the survey block (docs/benchmarks.md). Not applied to the CUDA backend.
  double max_particle_steps_per_thread = 2e9;
  // --- NBV extraction ---------------------------------------------------------------------
  std::uint32_t max_viewpoints = 15;   ///< NBVs returned after merging
  std::uint32_t candidate_cells = 200; ///< top-k gain cells considered before merging
  float merge_radius = 7.5f;           ///< NBVs closer than this merge, m
  float view_lift = 4.0f;              ///< first height tried above the gap, m
  float view_lift_max = 15.0f;         ///< highest height tried above the gap, m
  float view_standoff = 2.0f;          ///< horizontal set-back toward the vehicle, m
  float view_clearance = 1.5f;         ///< free radius around the view position, m
  // --- survey scale: tiles ----------------------------------------------------------------
  /// A box wider (in x or y) than tile_size + 2 * tile_overlap is simulated in tiles: square
  /// cores of at most tile_size (the paper's box), each simulated over its core widened by
  /// tile_overlap on every side (within b), so that a gap at a core's edge lies whole inside one
  /// simulation. What the paper sets for its box then holds per tile: particle_count per
  /// tile_size^2 of a tile's area (the density of the paper's 16k over 64 x 64 m),
  /// candidate_cells per tile, and max_steps and max_time_ms per tile run. A tile runs only
  /// when new colliders reached its box since its last run (the others keep their gain); the
  /// CPU runs its tiles on cpu_threads workers at once, the GPU one after another, each with
  /// fresh particles and tables, so memory stays that of the tiles in flight. Gain cells
  /// count where their centre lies in a core, and the gaps are ranked over all tiles' cells
  /// at once, as over one box. m; 0 = one simulation over the whole box.
  float tile_size = 64.0f;
  float tile_overlap = 8.0f;           ///< m each side; < tile_size / 2
  // --- runtime ----------------------------------------------------------------------------
  std::uint64_t seed = 1;
  std::uint32_t cpu_threads = 0;       ///< CPU backend threads; 0 = hardware concurrency
};

/// Throws std::invalid_argument naming the first bad field (or the box) and its value.
void validate(const SimulationParams& params, const Box& box);

/// The steps a particle at rest needs to fall `drop` metres (see fall_steps_factor).
std::uint32_t fallSteps(float drop, const SimulationParams& params);

/// The default fall_steps_factor of `nbv plan`: two falls of the drop.
inline constexpr float kPlanFallStepsFactor = 2.f;

/// d actually used for downsampling (resolves the "auto" 0).
float colliderMinDistance(const SimulationParams& params);

}  // namespace nbv
