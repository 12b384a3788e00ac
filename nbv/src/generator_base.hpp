#pragma once
// What both backends share around their steps: the run() loop (time budget, convergence
// checks, view positions), collider bookkeeping and the gain read-back. A backend implements
// the steps, the gain read-back and the collider upload.
#include <cstdint>
#include <memory>
#include <vector>

#include "colliders.hpp"
#include "gap_ranking.hpp"
#include "geometry.hpp"
#include "nbv/generator.hpp"

namespace nbv::detail {

/// Steps the CUDA backend captures in one graph (a whole number of its step phases); a
/// time-bounded run() simulates in chunks of this many, so its launches stay whole graphs.
constexpr std::uint32_t kStepBatch = 24;

/// Sets of GPU cell lists in rotation: a step reads one, fills the next and empties the one
/// read before, so that one kernel per step suffices (no insert or clear launches).
constexpr int kCellListSets = 3;

/// One round of the simulation without view positions: the gain cells as last read, the gaps
/// ranked from them, and how the round ended.
struct SimulatedRound {
  std::vector<CellGain> cells;
  std::vector<GapCluster> gaps;
  std::uint32_t steps = 0;
  bool converged = false;
  std::uint64_t gain_events = 0;
};

/// The run() loop, collider bookkeeping and read-back shared by both backends. A backend
/// implements the steps, the gain read-back and the collider upload.
class GeneratorBase : public NbvGenerator {
 public:
  GeneratorBase(const SimulationParams& params, const Box& box);
  void addColliders(const std::vector<Eigen::Vector3f>& points) final;
  NbvResult run(const Eigen::Vector3f& vehicle_position) final;
  /// run()'s simulation: steps until the ranking converges or the step/time budget ends.
  SimulatedRound simulateRound();
  std::size_t colliderCount() const final { return colliders_.size(); }
  std::vector<GainCell> gainCells() const final;
  /// The steps a run takes at most: max_steps, or with fall_steps_factor those of the box's drop.
  std::uint32_t stepBudget() const;
  /// The drop of fall_steps_factor, m.
  float boxDrop() const;
  /// G_IG's geometry (a cell's index in CellGain::cell is linear in it).
  const GridGeometry& gainGrid() const { return geo_.gain; }

 protected:
  virtual void uploadColliders(const std::vector<Float4>& added) = 0;
  virtual void resetGain() = 0;
  virtual void simulate(std::uint32_t steps) = 0;
  /// True where simulate() only queues the steps (the GPU): run() then queues the next check
  /// interval before it ranks the gain of the last, so the device does not wait for the host.
  virtual bool queuesSteps() const { return false; }
  /// Takes G_IG's cells as they stand after the steps queued so far, for readGain(). A
  /// backend whose simulate() returns with its steps done reads them in readGain() instead.
  virtual void snapshotGain() {}
  /// G_IG's cells with gain: of this round's last snapshotGain(), or where none was taken
  /// since resetGain(), as of now.
  virtual std::vector<CellGain> readGain() const = 0;

  /// Overflows of the GPU cell lists (see NbvResult); the sort path has none.
  virtual std::uint64_t cellListOverflows() const { return 0; }
  /// The spans the step reads, or nullptr when skip_free_fall is off.
  const ColumnSpan* columnsOrNull() const { return params_.skip_free_fall ? columns_.data() : nullptr; }

  SimulationParams params_;
  Box box_;
  Geometry geo_;
  ColliderSet colliders_;
  ColumnExtremes column_extremes_;   ///< of colliders_
  std::vector<ColumnSpan> columns_;  ///< of colliders_, updated before uploadColliders()
  std::vector<std::uint8_t> open_columns_;  ///< of colliders_ on G_IG (count_open_edges off), made when a run needs it
};

/// Up to max_count positions of `particles` (P_pos, id in w), strided, in id order.
std::vector<Eigen::Vector3f> sampleById(std::vector<Float4> particles, std::size_t max_count);

/// Table I's bytes for one simulation over `box` (no tiles).
MemoryEstimate estimateBoxMemory(const SimulationParams& params, const Box& box, std::size_t colliders, Backend backend);

/// Throws std::runtime_error "WHAT need N MiB (particles, spatial hash, gain grid) but the
/// host has M MiB available: ADVICE" when the tables exceed the host's available memory.
void requireTablesFit(const MemoryEstimate& need, const char* what, const char* advice);

std::unique_ptr<GeneratorBase> makeCpuGenerator(const SimulationParams& params, const Box& box);
#ifdef NBV_HAVE_CUDA
std::unique_ptr<GeneratorBase> makeCudaGenerator(const SimulationParams& params, const Box& box);
#endif

}  // namespace nbv::detail
