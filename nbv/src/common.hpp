#pragma once
// What both backends share: the geometry derived from the parameters, the host-side collider
// set (downsampling and clearance queries through the collider hash), NBV extraction from the
// gain grid, convergence of the ranking, and the run() loop around a backend's steps.
#include <functional>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "nbv/generator.hpp"
#include "nbv/physics.hpp"

namespace nbv::detail {

struct Geometry {
  HashGrid hash;      ///< G_SHT, shared by particles and colliders
  GridGeometry gain;  ///< G_IG
  StepConstants step;
};

Geometry makeGeometry(const SimulationParams& params, const Box& box);

/// Origin of binary16 collider positions: the centre of b.
inline Float3 halfOrigin(const Box& b) {
  const Eigen::Vector3f c = 0.5f * (b.min + b.max);
  return Float3{c.x(), c.y(), c.z()};
}

/// The spatial hash of a point set: `keys` sorted as (cell key << 32 | index) (ties broken by
/// index, so deterministic), CellStart/CellStop filled for the occupied keys, which are listed
/// in `occupied` (the next call resets only those, not the whole table). Keys of points
/// outside the grid are kOutside and sort last, with no range.
void sortByCell(const HashGrid& grid, const Float4* points, std::uint32_t n, std::uint32_t threads,
                std::vector<std::uint64_t>& keys, std::vector<std::uint32_t>& start,
                std::vector<std::uint32_t>& stop, std::vector<std::uint32_t>& occupied);

/// One cell of G_IG with gain: count and the sum of the contact points that raised it.
struct CellGain {
  std::uint32_t cell;
  std::uint32_t count;
  float sx, sy, sz;
};

/// The colliders kept after downsampling, with a sparse host hash over G_SHT's cells.
class ColliderSet {
 public:
  ColliderSet(const HashGrid& grid, float min_distance) : grid_(grid), min_distance_(min_distance) {}
  /// Keeps each point that lies in the grid and has no kept collider closer than d;
  /// returns the newly kept points (what a backend uploads).
  std::vector<Float4> add(const std::vector<Eigen::Vector3f>& points);
  /// True when no collider lies within `radius` of p.
  bool isFree(const Float3& p, float radius) const;
  std::size_t size() const { return points_.size(); }
  const std::vector<Float4>& points() const { return points_; }

 private:
  bool anyWithin(const Float3& p, float radius) const;
  HashGrid grid_;
  float min_distance_;
  std::vector<Float4> points_;
  std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> cells_;  // linear cell -> points
};

/// The highest and the lowest collider in each hash column (x fastest), kept up to date point
/// by point: a round adds its new colliders, not the whole cloud again.
struct ColumnExtremes {
  explicit ColumnExtremes(const HashGrid& grid);  ///< no collider yet
  void add(const HashGrid& grid, const std::vector<Float4>& colliders);
  std::vector<float> high, low;  ///< -inf / +inf in a column without colliders
};

/// The free-fall span of every hash column (x fastest) for colliders of these extremes: the
/// highest collider within free_fall_reach plus free_fall_clearance (at most b's top) and the
/// lowest minus it; bottom = +inf where no collider is near.
std::vector<ColumnSpan> columnSpans(const HashGrid& grid, const ColumnExtremes& extremes,
                                    const SimulationParams& params, const Box& box);

/// A gap: gain cells merged within merge_radius, with their summed count and the mean contact
/// point (the paper's NBV before a view position is found for it).
struct GapCluster {
  double gain = 0;
  Eigen::Vector3f gap = Eigen::Vector3f::Zero();
};

/// Every gap among the top candidate_cells gain cells (top-k without sorting the whole
/// grid), by falling gain.
std::vector<GapCluster> rankGaps(std::vector<CellGain> cells, const SimulationParams& params);

/// The NBVs of the best max_viewpoints gaps that have a view position (rank, gains, view).
std::vector<Viewpoint> placeViewpoints(const std::vector<GapCluster>& gaps, const SimulationParams& params,
                                       const Box& box, const ColliderSet& colliders,
                                       const Eigen::Vector3f& vehicle);

/// The paper's Fig. 7 rule: the normalised ranking stops changing.
class ConvergenceTracker {
 public:
  explicit ConvergenceTracker(const SimulationParams& params) : params_(params) {}
  /// Feeds the gaps of one check; true once the ranking was stable for stable_checks checks.
  bool update(const std::vector<GapCluster>& gaps, std::uint64_t gain_events);

 private:
  const SimulationParams& params_;
  std::vector<GapCluster> previous_;
  std::uint32_t stable_ = 0;
};

/// Steps the CUDA backend captures in one graph (a whole number of its step phases); a
/// time-bounded run() simulates in chunks of this many, so its launches stay whole graphs.
constexpr std::uint32_t kStepBatch = 24;

/// Sets of GPU cell lists in rotation: a step reads one, fills the next and empties the one
/// read before, so that one kernel per step suffices (no insert or clear launches).
constexpr int kCellListSets = 3;

/// The run() loop, collider bookkeeping and read-back shared by both backends. A backend
/// implements the steps, the gain read-back and the collider upload.
class GeneratorBase : public NbvGenerator {
 public:
  GeneratorBase(const SimulationParams& params, const Box& box);
  void addColliders(const std::vector<Eigen::Vector3f>& points) final;
  NbvResult run(const Eigen::Vector3f& vehicle_position) final;
  std::size_t colliderCount() const final { return colliders_.size(); }
  std::vector<GainCell> gainCells() const final;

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
};

/// Up to max_count positions of `particles` (P_pos, id in w), strided, in id order.
std::vector<Eigen::Vector3f> sampleById(std::vector<Float4> particles, std::size_t max_count);

/// Splits [0, n) over `threads` std::threads (the calling thread takes the first chunk).
void parallelFor(std::uint32_t n, std::uint32_t threads,
                 const std::function<void(std::uint32_t, std::uint32_t)>& body);

std::unique_ptr<NbvGenerator> makeCpuGenerator(const SimulationParams& params, const Box& box);
#ifdef NBV_HAVE_CUDA
std::unique_ptr<NbvGenerator> makeCudaGenerator(const SimulationParams& params, const Box& box);
#endif

}  // namespace nbv::detail
