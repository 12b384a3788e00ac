#pragma once
// The particle next-best-view generator (Adler et al.): pours particles over a collider
// cloud; cells where particles last touched the cloud before falling to the floor of b are
// gaps, ranked by how many particles passed. An OMPL-style small abstract interface with a
// CPU and a CUDA backend.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "nbv/params.hpp"
#include "nbv/viewpoint.hpp"

namespace nbv {

struct NbvResult {
  std::vector<Viewpoint> viewpoints;  ///< ranked (rank 1 first), merged within merge_radius
  int steps = 0;                      ///< simulation steps this run() took
  bool converged = false;             ///< false: the step or time budget ended it
  std::string backend;                ///< backendName()
  double compute_ms = 0;              ///< wall time of run()
  std::size_t device_bytes = 0;       ///< memory the simulation holds (device or host)
  std::size_t colliders = 0;          ///< colliders after downsampling
  std::uint64_t gain_events = 0;      ///< floor hits that raised a gain cell, in total
  /// Particles that found their cell list full since the generator was made (GPU cell lists
  /// only): their neighbours missed them for that step. 0 is expected (see kCellListCapacity).
  std::uint64_t cell_list_overflows = 0;
  /// A tiled box (SimulationParams::tile_size): its tiles, and those simulated this round (the
  /// others had no new colliders and kept their gain). `steps` is then the fewest any tile
  /// with colliders took, `converged` whether every one converged. 1 and 1 for one box.
  std::uint32_t tiles = 1, tiles_run = 1;
};

/// One cell of G_IG with gain > 0 (read-back for the report page).
struct GainCell {
  Eigen::Vector3f centre;
  std::uint32_t count = 0;
};

/// Bytes of the tables of Table I for a configuration (both backends allocate these).
struct MemoryEstimate {
  std::size_t particles = 0;  ///< P_pos, P_vel, P_col (twice: sorted and unsorted), keys
  std::size_t colliders = 0;  ///< C_pos and its keys
  std::size_t hash_tables = 0;  ///< CellStart/CellStop for particles and colliders
  std::size_t gain_grid = 0;  ///< G_IG counts and contact sums
  std::size_t scratch = 0;    ///< sort scratch and read-back buffers
  std::size_t cell_lists = 0;  ///< the CUDA backend's cell lists (small particle counts)
  std::size_t total() const { return particles + colliders + hash_tables + gain_grid + scratch + cell_lists; }
};

MemoryEstimate estimateMemory(const SimulationParams& params, const Box& box,
                              std::size_t colliders, Backend backend = Backend::Cpu);

/// Memory the host can give without swapping (MemAvailable), bytes; 0 when unknown: what the
/// CPU tables are checked against up front (and `nbv plan`'s cloud).
std::size_t availableHostMemory();

/// The least particle-steps a run over `box` takes: tiles x particles a tile x the least steps
/// of its budget (see SimulationParams::max_particle_steps_per_thread).
double leastParticleSteps(const SimulationParams& params, const Box& box);

/// What `nbv plan` checks before minutes of work: validate(), then on the CPU backend that
/// the tables of the runs in flight fit the host's available memory (estimateMemory) and
/// that leastParticleSteps is within max_particle_steps_per_thread x cpu_threads. Throws
/// std::runtime_error with the figure and the settings to change.
void requireFeasibleRun(const SimulationParams& params, const Box& box, Backend backend);

class NbvGenerator {
 public:
  /// Throws std::invalid_argument naming the field on bad params or box, std::runtime_error
  /// when Cuda is asked for and no device answers or its memory is too small. Auto picks
  /// CUDA when a device answers, else the CPU; backendName() says which was chosen.
  static std::unique_ptr<NbvGenerator> create(Backend backend, const SimulationParams& params,
                                              const Box& box);
  virtual ~NbvGenerator() = default;

  /// Adds scan points: downsampled against the colliders already held (a point closer than
  /// d to one is dropped); only the kept new points are uploaded. Points outside b are dropped.
  virtual void addColliders(const std::vector<Eigen::Vector3f>& points) = 0;
  /// Runs one NBV round until the ranking converges or the step/time budget ends. Particles
  /// keep their state between rounds; the gain grid restarts at zero each round.
  virtual NbvResult run(const Eigen::Vector3f& vehicle_position) = 0;
  /// Runs exactly `steps` steps without extraction (benchmarks): ms per step by stage, and
  /// "total", the ms per step of the whole pipeline as it runs in run().
  virtual std::vector<std::pair<std::string, double>> runSteps(int steps) = 0;
  virtual std::string backendName() const = 0;
  /// Threads that share one particle's contact search in a step (SimulationParams::
  /// lanes_per_particle as resolved; 1 on the CPU and the GPU's sort path).
  virtual std::uint32_t lanesPerParticle() const { return 1; }
  virtual std::size_t colliderCount() const = 0;
  /// Called as each tile of a run ends (done of total, from the worker that ran it, one call
  /// at a time): `nbv plan`'s progress. A box of one simulation has no tiles and never calls it.
  using TileProgress = std::function<void(std::size_t done, std::size_t total)>;
  virtual void setTileProgress(TileProgress progress) { (void)progress; }
  virtual std::size_t deviceBytes() const = 0;

  /// G_IG's cells with gain > 0 of the last round.
  virtual std::vector<GainCell> gainCells() const = 0;
  /// Up to max_count particle positions, evenly strided over the particles in id order.
  virtual std::vector<Eigen::Vector3f> particleSample(std::size_t max_count) const = 0;
};

}  // namespace nbv
