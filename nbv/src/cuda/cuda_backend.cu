// The CUDA backend: one thread per particle (for few particles, a group of lanes sharing its
// contact search) running physics.hpp's step; CUB radix sort over only the key bits the cell
// count needs; the steps between two convergence checks run as CUDA-graph replays with no
// host synchronisation; G_IG is compacted on the device straight into page-locked host
// memory, so that only the cells with gain travel back, while the next steps run.
#include <cub/block/block_load.cuh>
#include <cub/block/block_radix_sort.cuh>
#include <cub/block/block_store.cuh>
#include <cub/device/device_radix_sort.cuh>

#include <algorithm>
#include <sstream>

#include "../generator_base.hpp"
#include "cuda_check.cuh"
#include "nbv/cuda_device.hpp"

namespace nbv::detail {
namespace {

constexpr int kBlock = 256;
constexpr std::uint32_t kCompactCap = 1u << 16;  ///< gain cells read back without a full copy

unsigned blocks(std::uint32_t n) { return (n + kBlock - 1) / kBlock; }

/// A device allocation that counts its bytes and frees itself.
template <class T>
class DeviceArray {
 public:
  DeviceArray() = default;
  DeviceArray(const DeviceArray&) = delete;
  DeviceArray& operator=(const DeviceArray&) = delete;
  ~DeviceArray() { release(); }
  void allocate(std::size_t n, std::size_t& counter) {
    release();
    if (n == 0) n = 1;
    NBV_CUDA_CHECK(cudaMalloc(&ptr_, n * sizeof(T)));
    size_ = n;
    counter += n * sizeof(T);
    counter_ = &counter;
  }
  void release() {
    if (ptr_) {
      cudaFree(ptr_);  // never fails for a valid pointer; a destructor must not throw
      *counter_ -= size_ * sizeof(T);
    }
    ptr_ = nullptr;
    size_ = 0;
  }
  void swap(DeviceArray& o) {
    std::swap(ptr_, o.ptr_);
    std::swap(size_, o.size_);
    std::swap(counter_, o.counter_);
  }
  T* get() const { return ptr_; }
  std::size_t size() const { return size_; }
  std::size_t bytes() const { return size_ * sizeof(T); }

 private:
  T* ptr_ = nullptr;
  std::size_t size_ = 0;
  std::size_t* counter_ = nullptr;
};

/// G_IG's cells with gain as a check takes them, in mapped page-locked host memory: the
/// compaction writes the cells straight to the host, so reading them waits for that check's
/// event alone, not for the steps queued after it.
struct GainSnapshot {
  std::uint32_t count;      ///< cells with gain (those past kCompactCap are not held)
  std::uint32_t overflows;  ///< cell-list overflows so far
  CellGain cells[kCompactCap];
};

/// A GainSnapshot in page-locked host memory that frees itself.
class PinnedSnapshot {
 public:
  PinnedSnapshot() {
    NBV_CUDA_CHECK(cudaHostAlloc(reinterpret_cast<void**>(&ptr_), sizeof(GainSnapshot), cudaHostAllocMapped));
    NBV_CUDA_CHECK(cudaHostGetDevicePointer(reinterpret_cast<void**>(&device_), ptr_, 0));
  }
  PinnedSnapshot(const PinnedSnapshot&) = delete;
  PinnedSnapshot& operator=(const PinnedSnapshot&) = delete;
  ~PinnedSnapshot() { cudaFreeHost(ptr_); }  // never fails for a valid pointer
  GainSnapshot* get() const { return ptr_; }
  GainSnapshot* device() const { return device_; }  ///< the same memory, as kernels address it

 private:
  GainSnapshot* ptr_ = nullptr;
  GainSnapshot* device_ = nullptr;
};

// Up to kSmallSort keys sort inside one block: one launch instead of the device sort's
// several passes, which at 16k particles cost more in launch gaps than in work.
constexpr int kSmallThreads = 1024;
constexpr int kSmallItems = 16;
constexpr std::uint32_t kSmallSort = kSmallThreads * kSmallItems;
using SmallSort = cub::BlockRadixSort<std::uint32_t, kSmallThreads, kSmallItems, std::uint32_t>;

__global__ void __launch_bounds__(kSmallThreads) smallSortKernel(const std::uint32_t* keys_in, const std::uint32_t* vals_in,
                                                                 std::uint32_t* keys_out, std::uint32_t* vals_out,
                                                                 std::uint32_t n, int bits) {
  extern __shared__ __align__(16) unsigned char smem[];
  auto& temp = *reinterpret_cast<typename SmallSort::TempStorage*>(smem);
  std::uint32_t k[kSmallItems], v[kSmallItems];
  // Padding keys sort last (all bits set within the sorted range), so they land past n.
  cub::LoadDirectBlocked(threadIdx.x, keys_in, k, n, (1u << bits) - 1u);
  cub::LoadDirectBlocked(threadIdx.x, vals_in, v, n, 0u);
  SmallSort(temp).SortBlockedToStriped(k, v, 0, bits);
  cub::StoreDirectStriped<kSmallThreads>(threadIdx.x, keys_out, k, n);
  cub::StoreDirectStriped<kSmallThreads>(threadIdx.x, vals_out, v, n);
}

__global__ void spawnKernel(StepConstants c, Float4* pos, Float4* vel, Float4* col,
                            std::uint32_t* keys, std::uint32_t* vals, HashGrid grid,
                            std::uint32_t sentinel, std::uint32_t n) {
  const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i >= n) return;
  Float4 p, v, k;
  spawnParticle(c, grid.geom, nullptr, i, 0, p, v, k);
  pos[i] = p;
  vel[i] = v;
  col[i] = k;
  const std::uint32_t key = grid.keyOf(p.x, p.y, p.z);
  keys[i] = key == GridGeometry::kOutside ? sentinel : key;
  vals[i] = i;
}

/// The initial placement's particles that touched nothing yet, poured again over new colliders.
__global__ void pourAgainKernel(StepConstants c, HashGrid grid, const ColumnSpan* columns, Float4* pos, Float4* vel,
                                Float4* col, std::uint32_t* keys, std::uint32_t sentinel, std::uint32_t n) {
  const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i >= n) return;
  Float4 p = pos[i], v = vel[i], k = col[i];
  if (!pourAgainIfFresh(c, grid.geom, columns, p, v, k)) return;
  pos[i] = p;
  vel[i] = v;
  col[i] = k;
  const std::uint32_t key = grid.keyOf(p.x, p.y, p.z);
  keys[i] = key == GridGeometry::kOutside ? sentinel : key;
}

/// Empties the CellStart entries the previous step filled (cheaper than clearing the table).
__global__ void clearRangesKernel(const std::uint32_t* sorted_keys, std::uint32_t* start,
                                  std::uint32_t sentinel, std::uint32_t n) {
  const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i >= n) return;
  const std::uint32_t key = sorted_keys[i];
  if (key < sentinel && (i == 0 || sorted_keys[i - 1] != key)) start[key] = Tables::kEmpty;
}

/// Gathers the state into cell order and fills CellStart/CellStop (Algorithm 1, l. 9-19).
__global__ void reorderKernel(const std::uint32_t* keys, const std::uint32_t* vals,
                              const Float4* pos, const Float4* vel, const Float4* col,
                              Float4* spos, Float4* svel, Float4* scol, std::uint32_t* start,
                              std::uint32_t* stop, std::uint32_t sentinel, std::uint32_t n) {
  const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i >= n) return;
  const std::uint32_t src = vals[i];
  spos[i] = pos[src];
  if (svel) svel[i] = vel[src];  // colliders have no velocity or contact
  if (scol) scol[i] = col[src];
  const std::uint32_t key = keys[i];
  if (key >= sentinel) return;
  if (i == 0 || keys[i - 1] != key) start[key] = i;
  if (i + 1 == n || keys[i + 1] != key) stop[key] = i + 1;
}

/// Cell lists: particle i takes a slot of its cell (slots past the capacity are counted as
/// overflows, which the step then misses).
__device__ void insertInCellList(std::uint32_t i, std::uint32_t key, std::uint32_t* count, std::uint32_t* list,
                                 std::uint32_t* overflows) {
  const std::uint32_t slot = atomicAdd(&count[key], 1u);
  if (slot < kCellListCapacity) list[std::size_t(key) * kCellListCapacity + slot] = i;
  else atomicAdd(overflows, 1u);
}

/// Fills one set of cell lists from scratch (after the particles moved outside a step).
__global__ void insertKernel(const std::uint32_t* keys, std::uint32_t* count, std::uint32_t* list,
                             std::uint32_t* overflows, std::uint32_t sentinel, std::uint32_t n) {
  const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i < n && keys[i] < sentinel) insertInCellList(i, keys[i], count, list, overflows);
}

/// Where a step's results go: the new state, G_IG, and the cell keys for the next step.
struct StepOutputs {
  Float4 *pos, *vel, *col;
  std::uint32_t* gain;
  float* sums;
  GridGeometry gain_grid;
  std::uint32_t *keys, *vals;  ///< vals: nullptr where the step needs none (cell lists)
  std::uint32_t sentinel;
  /// Cell lists (nullptr on the sort path). Three sets rotate so that one kernel per step
  /// suffices: the step reads one set, fills the next step's and empties the one read a step
  /// ago, at the keys `keys` still holds from then.
  std::uint32_t *next_count, *next_list, *stale_count, *overflows;
};

/// Stores particle i's new state, adds its floor hit to G_IG atomically, and hashes the new
/// position for the next step.
__device__ void storeStep(const StepOutputs& o, const HashGrid& grid, std::uint32_t i, const Float4& p,
                          const Float4& v, const Float4& k, const FloorHit& hit) {
  o.pos[i] = p;
  o.vel[i] = v;
  o.col[i] = k;
  if (hit.counted) {
    const std::uint32_t cell = o.gain_grid.linearIndex(o.gain_grid.cellOf(hit.point.x, hit.point.y, hit.point.z));
    if (cell != GridGeometry::kOutside) {
      atomicAdd(&o.gain[cell], 1u);
      atomicAdd(&o.sums[3 * cell], hit.point.x);
      atomicAdd(&o.sums[3 * cell + 1], hit.point.y);
      atomicAdd(&o.sums[3 * cell + 2], hit.point.z);
    }
  }
  std::uint32_t key = grid.keyOf(p.x, p.y, p.z);
  if (key == GridGeometry::kOutside) key = o.sentinel;
  if (o.next_count) {
    const std::uint32_t stale = o.keys[i];
    if (stale < o.sentinel) o.stale_count[stale] = 0;
    if (key < o.sentinel) insertInCellList(i, key, o.next_count, o.next_list, o.overflows);
  }
  o.keys[i] = key;
  if (o.vals) o.vals[i] = i;
}

/// G lanes per particle (G = 1, 2, ..., 32): lane l takes the neighbour units l, l + G, ...,
/// the group sums the accelerations and keeps the deepest contact, its first lane integrates.
/// Few particles need G > 1: one thread each would leave most of the GPU idle and each
/// thread's chain of dependent cell look-ups unhidden.
template <int G>
__global__ void groupStepKernel(Tables t, const Float4* col_in, StepConstants c, StepOutputs o, std::uint32_t n) {
  const std::uint32_t thread = blockIdx.x * blockDim.x + threadIdx.x;
  const std::uint32_t i = thread / G;
  const int lane = static_cast<int>(thread % G);
  const bool live = i < n;  // the whole warp goes on to the shuffles: no early return
  ContactTracker contact;
  Float3 acc = live ? touchNeighbours(t, i, c, lane, G, contact) : Float3{0.f, 0.f, 0.f};
  for (int offset = G / 2; offset > 0; offset /= 2) {  // xor offsets below G stay in the group
    acc.x += __shfl_xor_sync(0xffffffffu, acc.x, offset);
    acc.y += __shfl_xor_sync(0xffffffffu, acc.y, offset);
    acc.z += __shfl_xor_sync(0xffffffffu, acc.z, offset);
    const float best = __shfl_xor_sync(0xffffffffu, contact.best, offset);
    const Float3 point{__shfl_xor_sync(0xffffffffu, contact.point.x, offset),
                       __shfl_xor_sync(0xffffffffu, contact.point.y, offset),
                       __shfl_xor_sync(0xffffffffu, contact.point.z, offset)};
    if (best < contact.best) {
      contact.best = best;
      contact.point = point;
    }
  }
  if (!live || lane != 0) return;
  Float4 np, nv, nk;
  const FloorHit hit = finishStep(t, col_in, i, c, c.dt * acc, contact, np, nv, nk);
  storeStep(o, t.grid, i, np, nv, nk, hit);
}

using StepKernel = void (*)(Tables, const Float4*, StepConstants, StepOutputs, std::uint32_t);
/// The step kernel of 2^k lanes per particle.
constexpr StepKernel kGroupStepKernels[] = {groupStepKernel<1>, groupStepKernel<2>,  groupStepKernel<4>,
                                            groupStepKernel<8>, groupStepKernel<16>, groupStepKernel<32>};

/// log2 of the lanes per particle: `requested`, or for 0 the most lanes (up to 32) whose
/// threads for n particles the device holds at once, so that the step runs in one wave.
int laneShift(std::uint32_t requested, std::uint32_t n) {
  int shift = 0;
  if (requested) {
    while ((1u << shift) < requested) ++shift;
    return shift;
  }
  int device = 0, sms = 0;
  NBV_CUDA_CHECK(cudaGetDevice(&device));
  NBV_CUDA_CHECK(cudaDeviceGetAttribute(&sms, cudaDevAttrMultiProcessorCount, device));
  for (shift = 5; shift > 0; --shift) {
    int blocks_per_sm = 0;
    NBV_CUDA_CHECK(cudaOccupancyMaxActiveBlocksPerMultiprocessor(&blocks_per_sm, kGroupStepKernels[shift], kBlock, 0));
    if ((std::uint64_t(n) << shift) <= std::uint64_t(blocks_per_sm) * kBlock * sms) break;
  }
  return shift;
}

__global__ void colliderKeysKernel(const Float4* c, std::uint32_t* keys, std::uint32_t* vals,
                                   HashGrid grid, std::uint32_t sentinel, std::uint32_t n) {
  const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i >= n) return;
  const std::uint32_t key = grid.keyOf(c[i].x, c[i].y, c[i].z);
  keys[i] = key == GridGeometry::kOutside ? sentinel : key;
  vals[i] = i;
}

__global__ void halfCollidersKernel(const Float4* c, Half4* out, Float3 origin, std::uint32_t n) {
  const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i < n) out[i] = toHalf(c[i], origin);
}

__global__ void compactGainKernel(const std::uint32_t* gain, const float* sums, CellGain* out,
                                  std::uint32_t* count, std::uint32_t cap, std::uint32_t cells) {
  const std::uint32_t c = blockIdx.x * blockDim.x + threadIdx.x;
  if (c >= cells || gain[c] == 0) return;
  const std::uint32_t slot = atomicAdd(count, 1u);
  if (slot < cap) out[slot] = CellGain{c, gain[c], sums[3 * c], sums[3 * c + 1], sums[3 * c + 2]};
}

class CudaGenerator final : public GeneratorBase {
 public:
  CudaGenerator(const SimulationParams& params, const Box& box) : GeneratorBase(params, box) {
    const auto dev = queryCudaDevice();
    if (!dev) throw std::runtime_error("nbv cuda: no CUDA device answers");
    name_ = "cuda (" + dev->name + ")";
    const std::uint32_t n = params.particle_count;
    sentinel_ = geo_.hash.keyCount();
    sort_bits_ = bitsFor(sentinel_);
    cell_lists_ = n <= params.cell_list_max_particles;
    lane_shift_ = cell_lists_ ? laneShift(params.lanes_per_particle, n) : 0;
    stage_names_ = cell_lists_ ? std::vector<std::string>{"collide_integrate_insert"}
                               : std::vector<std::string>{"clear", "sort", "reorder", "collide_integrate"};
    requireMemory(estimateMemory(params, box, kInitialColliders, Backend::Cuda).total(), "the simulation tables");
    NBV_CUDA_CHECK(cudaStreamCreateWithFlags(&stream_, cudaStreamNonBlocking));
    // The one-block sort needs 66 KiB of opt-in shared memory (Volta and later have it).
    int optin = 0;
    NBV_CUDA_CHECK(cudaDeviceGetAttribute(&optin, cudaDevAttrMaxSharedMemoryPerBlockOptin, 0));
    small_sort_ = n <= kSmallSort && optin >= int(sizeof(SmallSort::TempStorage));
    if (small_sort_) {
      NBV_CUDA_CHECK(cudaFuncSetAttribute(smallSortKernel, cudaFuncAttributeMaxDynamicSharedMemorySize,
                                          int(sizeof(SmallSort::TempStorage))));
    }
    for (auto* a : {&pos_, &vel_, &col_, &spos_, &svel_, &scol_}) a->allocate(n, bytes_);
    for (auto* a : {&keys_in_, &vals_in_, &keys_out_, &vals_out_}) a->allocate(n, bytes_);
    p_start_.allocate(sentinel_, bytes_);
    p_stop_.allocate(sentinel_, bytes_);
    c_start_.allocate(sentinel_, bytes_);
    c_stop_.allocate(sentinel_, bytes_);
    gain_.allocate(geo_.gain.cellCount(), bytes_);
    sums_.allocate(std::size_t(geo_.gain.cellCount()) * 3, bytes_);
    compact_count_.allocate(1, bytes_);
    bytes_ += sizeof(GainSnapshot);
    NBV_CUDA_CHECK(cudaEventCreateWithFlags(&snapshot_ready_, cudaEventDisableTiming));
    columns_d_.allocate(columns_.size(), bytes_);
    uploadColumns();
    for (int l = 0; l < kCellListSets; ++l) {
      list_count_[l].allocate(cell_lists_ ? sentinel_ : 1, bytes_);
      list_[l].allocate(cell_lists_ ? std::size_t(sentinel_) * kCellListCapacity : 1, bytes_);
    }
    overflows_.allocate(1, bytes_);
    NBV_CUDA_CHECK(cudaMemsetAsync(overflows_.get(), 0, overflows_.bytes(), stream_));
    std::size_t temp = 0;
    NBV_CUDA_CHECK(cub::DeviceRadixSort::SortPairs(nullptr, temp, keys_in_.get(), keys_out_.get(),
                                                   vals_in_.get(), vals_out_.get(), n, 0, sort_bits_, stream_));
    sort_temp_.allocate(temp, bytes_);
    NBV_CUDA_CHECK(cudaMemsetAsync(p_start_.get(), 0xff, p_start_.bytes(), stream_));
    NBV_CUDA_CHECK(cudaMemsetAsync(c_start_.get(), 0xff, c_start_.bytes(), stream_));
    NBV_CUDA_CHECK(cudaMemsetAsync(keys_out_.get(), 0xff, keys_out_.bytes(), stream_));
    growColliders(kInitialColliders);
    spawnKernel<<<blocks(n), kBlock, 0, stream_>>>(geo_.step, pos_.get(), vel_.get(), col_.get(),
                                                    keys_in_.get(), vals_in_.get(), geo_.hash, sentinel_, n);
    NBV_CUDA_CHECK(cudaGetLastError());
    NBV_CUDA_CHECK(cudaStreamSynchronize(stream_));
  }

  ~CudaGenerator() override {
    dropGraphs();
    if (snapshot_ready_) cudaEventDestroy(snapshot_ready_);
    if (stream_) cudaStreamDestroy(stream_);
  }

  std::string backendName() const override { return name_; }
  std::size_t deviceBytes() const override { return bytes_; }
  std::uint32_t lanesPerParticle() const override { return 1u << lane_shift_; }

  std::vector<std::pair<std::string, double>> runSteps(int steps) override {
    // Exactly `steps` steps: a few launched one by one with events between the stages (for
    // the breakdown; this adds the launch gaps the graphs remove, so the stages sum to more
    // than "total"), the rest as graph replays, which give "total".
    const int staged = std::min(steps / 2, 20);
    const int replayed = steps - staged;
    const int stages = static_cast<int>(stage_names_.size());
    std::vector<cudaEvent_t> ev(stages + 1);
    for (auto& e : ev) NBV_CUDA_CHECK(cudaEventCreate(&e));
    std::vector<double> stage_ms(stages, 0.0);
    refillStaleLists();
    for (int s = 0; s < staged; ++s) {
      NBV_CUDA_CHECK(cudaEventRecord(ev[0], stream_));
      for (int k = 0; k < stages; ++k) {
        launchStage(k);
        NBV_CUDA_CHECK(cudaEventRecord(ev[k + 1], stream_));
      }
      advancePhase();
      NBV_CUDA_CHECK(cudaEventSynchronize(ev[stages]));
      for (int k = 0; k < stages; ++k) {
        float ms = 0;
        NBV_CUDA_CHECK(cudaEventElapsedTime(&ms, ev[k], ev[k + 1]));
        stage_ms[k] += ms;
      }
    }
    ensureGraphs();  // instantiation stays out of the numbers
    NBV_CUDA_CHECK(cudaEventRecord(ev[0], stream_));
    simulate(static_cast<std::uint32_t>(replayed));
    NBV_CUDA_CHECK(cudaEventRecord(ev[1], stream_));
    NBV_CUDA_CHECK(cudaEventSynchronize(ev[1]));
    float total = 0;
    NBV_CUDA_CHECK(cudaEventElapsedTime(&total, ev[0], ev[1]));
    std::vector<std::pair<std::string, double>> out;
    for (int k = 0; k < stages; ++k) out.emplace_back(stage_names_[k], staged ? stage_ms[k] / staged : 0.0);
    out.emplace_back("total", replayed ? total / replayed : 0.0);
    for (auto& e : ev) cudaEventDestroy(e);
    return out;
  }

  std::vector<Eigen::Vector3f> particleSample(std::size_t max_count) const override {
    std::vector<Float4> host(pos_.size());
    NBV_CUDA_CHECK(cudaMemcpyAsync(host.data(), state(parity()).pos, pos_.bytes(), cudaMemcpyDeviceToHost, stream_));
    NBV_CUDA_CHECK(cudaStreamSynchronize(stream_));
    return sampleById(std::move(host), max_count);
  }

  std::uint64_t cellListOverflows() const override { return snapshot().overflows; }

 protected:
  void uploadColliders(const std::vector<Float4>& added) override {
    const std::size_t total = colliders_.size();
    if (total > coll_raw_.size()) growColliders(std::max(total, 2 * coll_raw_.size()));
    // Only the new points travel; the old ones are already on the device.
    NBV_CUDA_CHECK(cudaMemcpyAsync(coll_raw_.get() + (total - added.size()), added.data(),
                                   added.size() * sizeof(Float4), cudaMemcpyHostToDevice, stream_));
    held_colliders_ = total;
    rebuildColliderHash(static_cast<std::uint32_t>(total));
    uploadColumns();
    if (params_.skip_free_fall) {
      const std::uint32_t n = params_.particle_count;
      const State cur = state(parity());
      pourAgainKernel<<<blocks(n), kBlock, 0, stream_>>>(geo_.step, geo_.hash, columns_d_.get(), cur.pos, cur.vel, cur.col,
                                                         cur.keys, sentinel_, n);
      NBV_CUDA_CHECK(cudaGetLastError());
      lists_stale_ = true;
    }
    ensureGraphs();  // set up here, not in the next run()
  }

  void uploadColumns() {
    NBV_CUDA_CHECK(cudaMemcpyAsync(columns_d_.get(), columns_.data(), columns_d_.bytes(), cudaMemcpyHostToDevice, stream_));
    NBV_CUDA_CHECK(cudaStreamSynchronize(stream_));  // columns_ may change before the next step
  }

  void resetGain() override {
    snapshot_taken_ = false;
    NBV_CUDA_CHECK(cudaMemsetAsync(gain_.get(), 0, gain_.bytes(), stream_));
    NBV_CUDA_CHECK(cudaMemsetAsync(sums_.get(), 0, sums_.bytes(), stream_));
  }

  /// A batch of kStepBatch steps (a whole number of phases, so it ends in the phase it began
  /// in) and one single step from each phase.
  void ensureGraphs() {
    if (batch_graph_) return;
    const int start = phase_;
    batch_graph_ = capture(kStepBatch);
    batch_phase_ = start;
    for (int ph = 0; ph < phases(); ++ph) {
      phase_ = ph;
      single_graph_[ph] = capture(1);
    }
    phase_ = start;
  }

  void simulate(std::uint32_t steps) override {
    ensureGraphs();
    refillStaleLists();
    // Single steps up to the batch's phase, whole batches, then the rest one by one.
    for (; steps > 0 && phase_ != batch_phase_; --steps) launchSingle();
    for (; steps >= kStepBatch; steps -= kStepBatch) NBV_CUDA_CHECK(cudaGraphLaunch(batch_graph_, stream_));
    for (; steps > 0; --steps) launchSingle();
  }

  bool queuesSteps() const override { return true; }

  void snapshotGain() override {
    queueSnapshot();
    snapshot_taken_ = true;
  }

  std::vector<CellGain> readGain() const override {
    const GainSnapshot& snap = snapshot();
    if (snap.count <= kCompactCap) return {snap.cells, snap.cells + snap.count};
    // More cells with gain than the snapshot holds (rare: 2^16): the whole grid, as of the
    // steps queued so far.
    const std::uint32_t cells = geo_.gain.cellCount();
    std::vector<std::uint32_t> gain(cells);
    std::vector<float> sums(std::size_t(cells) * 3);
    NBV_CUDA_CHECK(cudaMemcpyAsync(gain.data(), gain_.get(), gain_.bytes(), cudaMemcpyDeviceToHost, stream_));
    NBV_CUDA_CHECK(cudaMemcpyAsync(sums.data(), sums_.get(), sums_.bytes(), cudaMemcpyDeviceToHost, stream_));
    NBV_CUDA_CHECK(cudaStreamSynchronize(stream_));
    std::vector<CellGain> out;
    for (std::uint32_t c = 0; c < cells; ++c) {
      if (gain[c]) out.push_back(CellGain{c, gain[c], sums[3 * c], sums[3 * c + 1], sums[3 * c + 2]});
    }
    return out;
  }

 private:
  static constexpr std::size_t kInitialColliders = 1 << 16;
  /// Cell lists rotate through kCellListSets sets and two particle states: the step pattern
  /// repeats every kPhases steps.
  static constexpr int kPhases = 2 * kCellListSets;
  static_assert(kStepBatch % kPhases == 0, "a batch must end in the phase it began in");

  /// Particle state and its cell keys; cell lists alternate two of them (the step reads one
  /// while writing the other), the sort path keeps its state in the first.
  struct State {
    Float4 *pos, *vel, *col;
    std::uint32_t* keys;
  };
  State state(int which) const {
    return which == 0 ? State{pos_.get(), vel_.get(), col_.get(), keys_in_.get()}
                      : State{spos_.get(), svel_.get(), scol_.get(), keys_out_.get()};
  }

  void requireMemory(std::size_t need, const char* what) const {
    std::size_t free = 0, total = 0;
    NBV_CUDA_CHECK(cudaMemGetInfo(&free, &total));
    if (need > free) {
      std::ostringstream msg;
      msg << "nbv cuda: " << what << " need " << need << " bytes (" << need / 1048576.0
          << " MiB) but the device has " << free << " bytes (" << free / 1048576.0 << " MiB) free of "
          << total;
      throw std::runtime_error(msg.str());
    }
  }

  /// Collider buffers for `capacity` points; the held points are copied device to device.
  void growColliders(std::size_t capacity) {
    requireMemory(capacity * (2 * sizeof(Float4) + 4 * sizeof(std::uint32_t)), "the collider buffers");
    DeviceArray<Float4> raw;
    raw.allocate(capacity, bytes_);
    if (coll_raw_.get() && colliders_.size() > 0) {
      // colliders_ already counts the points being added; only the held ones are on the device
      NBV_CUDA_CHECK(cudaMemcpyAsync(raw.get(), coll_raw_.get(), held_colliders_ * sizeof(Float4),
                                     cudaMemcpyDeviceToDevice, stream_));
      NBV_CUDA_CHECK(cudaStreamSynchronize(stream_));
    }
    raw.swap(coll_raw_);
    coll_sorted_.allocate(capacity, bytes_);
    coll_half_.allocate(params_.half_precision_colliders ? capacity : 1, bytes_);
    for (auto* a : {&ckeys_in_, &cvals_in_, &ckeys_out_, &cvals_out_}) a->allocate(capacity, bytes_);
    dropGraphs();  // the graphs hold the old pointers
  }

  void rebuildColliderHash(std::uint32_t count) {
    colliderKeysKernel<<<blocks(count), kBlock, 0, stream_>>>(coll_raw_.get(), ckeys_in_.get(), cvals_in_.get(),
                                                             geo_.hash, sentinel_, count);
    NBV_CUDA_CHECK(cudaGetLastError());
    std::size_t temp = 0;
    NBV_CUDA_CHECK(cub::DeviceRadixSort::SortPairs(nullptr, temp, ckeys_in_.get(), ckeys_out_.get(), cvals_in_.get(),
                                                   cvals_out_.get(), count, 0, sort_bits_, stream_));
    // Kept between rounds: an allocation and a free each round cost more than the sort.
    if (sort_scratch_.size() < temp) sort_scratch_.allocate(temp, bytes_);
    NBV_CUDA_CHECK(cub::DeviceRadixSort::SortPairs(sort_scratch_.get(), temp, ckeys_in_.get(), ckeys_out_.get(),
                                                   cvals_in_.get(), cvals_out_.get(), count, 0, sort_bits_, stream_));
    NBV_CUDA_CHECK(cudaMemsetAsync(c_start_.get(), 0xff, c_start_.bytes(), stream_));
    reorderKernel<<<blocks(count), kBlock, 0, stream_>>>(ckeys_out_.get(), cvals_out_.get(), coll_raw_.get(),
                                                        nullptr, nullptr, coll_sorted_.get(), nullptr, nullptr,
                                                        c_start_.get(), c_stop_.get(), sentinel_, count);
    NBV_CUDA_CHECK(cudaGetLastError());
    if (params_.half_precision_colliders) {
      halfCollidersKernel<<<blocks(count), kBlock, 0, stream_>>>(coll_sorted_.get(), coll_half_.get(), halfOrigin(box_), count);
      NBV_CUDA_CHECK(cudaGetLastError());
    }
    NBV_CUDA_CHECK(cudaStreamSynchronize(stream_));
  }

  int phases() const { return cell_lists_ ? kPhases : 1; }
  int parity() const { return phase_ % 2; }
  void advancePhase() { phase_ = (phase_ + 1) % phases(); }

  void launchSingle() {
    NBV_CUDA_CHECK(cudaGraphLaunch(single_graph_[phase_], stream_));
    advancePhase();
  }

  /// Compacts G_IG into the pinned snapshot behind the steps queued so far.
  void queueSnapshot() const {
    const std::uint32_t cells = geo_.gain.cellCount();
    GainSnapshot* snap = snapshot_.get();
    NBV_CUDA_CHECK(cudaMemsetAsync(compact_count_.get(), 0, sizeof(std::uint32_t), stream_));
    compactGainKernel<<<blocks(cells), kBlock, 0, stream_>>>(gain_.get(), sums_.get(), snapshot_.device()->cells,
                                                            compact_count_.get(), kCompactCap, cells);
    NBV_CUDA_CHECK(cudaGetLastError());
    NBV_CUDA_CHECK(cudaMemcpyAsync(&snap->count, compact_count_.get(), sizeof(std::uint32_t), cudaMemcpyDeviceToHost, stream_));
    NBV_CUDA_CHECK(cudaMemcpyAsync(&snap->overflows, overflows_.get(), sizeof(std::uint32_t), cudaMemcpyDeviceToHost, stream_));
    NBV_CUDA_CHECK(cudaEventRecord(snapshot_ready_, stream_));
  }

  /// This round's last snapshot once it has arrived, or without one a snapshot of now.
  const GainSnapshot& snapshot() const {
    if (!snapshot_taken_) queueSnapshot();
    NBV_CUDA_CHECK(cudaEventSynchronize(snapshot_ready_));
    return *snapshot_.get();
  }

  /// After the particles moved outside a step (spawn, pour again): empty every set and fill
  /// the current phase's from the current keys.
  void refillStaleLists() {
    if (!cell_lists_ || !lists_stale_) return;
    for (auto& count : list_count_) NBV_CUDA_CHECK(cudaMemsetAsync(count.get(), 0, count.bytes(), stream_));
    const std::uint32_t l = phase_ % kCellListSets, n = params_.particle_count;
    insertKernel<<<blocks(n), kBlock, 0, stream_>>>(state(parity()).keys, list_count_[l].get(), list_[l].get(),
                                                   overflows_.get(), sentinel_, n);
    NBV_CUDA_CHECK(cudaGetLastError());
    lists_stale_ = false;
  }

  void launchStage(int stage) {
    if (cell_lists_) launchCellListStage();
    else launchSortStage(stage);
    NBV_CUDA_CHECK(cudaGetLastError());
  }

  /// The tables of the current phase (its cell-list set on the cell-list path).
  Tables tables(const Float4* pos, const Float4* vel) const {
    const int l = phase_ % kCellListSets;
    return Tables{geo_.hash, pos, vel, p_start_.get(), p_stop_.get(), coll_sorted_.get(),
                  params_.half_precision_colliders ? coll_half_.get() : nullptr, halfOrigin(box_),
                  c_start_.get(), c_stop_.get(), params_.skip_free_fall ? columns_d_.get() : nullptr,
                  cell_lists_ ? list_[l].get() : nullptr, list_count_[l].get(), kCellListCapacity};
  }

  /// One kernel: collide and integrate from one state into the other, filling the next
  /// phase's cell lists and emptying those of the phase before.
  void launchCellListStage() {
    const std::uint32_t n = params_.particle_count;
    const State cur = state(parity()), next = state(parity() ^ 1);
    const int fill = (phase_ + 1) % kCellListSets, empty = (phase_ + 2) % kCellListSets;
    kGroupStepKernels[lane_shift_]<<<blocks(n << lane_shift_), kBlock, 0, stream_>>>(
        tables(cur.pos, cur.vel), cur.col, geo_.step,
        StepOutputs{next.pos, next.vel, next.col, gain_.get(), sums_.get(), geo_.gain, next.keys, nullptr, sentinel_,
                    list_count_[fill].get(), list_[fill].get(), list_count_[empty].get(), overflows_.get()},
        n);
  }

  /// clear the ranges -> radix sort -> reorder with cell ranges -> collide and integrate.
  void launchSortStage(int stage) {
    const std::uint32_t n = params_.particle_count;
    switch (stage) {
      case 0:
        clearRangesKernel<<<blocks(n), kBlock, 0, stream_>>>(keys_out_.get(), p_start_.get(), sentinel_, n);
        break;
      case 1: {
        if (small_sort_) {
          smallSortKernel<<<1, kSmallThreads, sizeof(SmallSort::TempStorage), stream_>>>(
              keys_in_.get(), vals_in_.get(), keys_out_.get(), vals_out_.get(), n, sort_bits_);
          break;
        }
        std::size_t temp = sort_temp_.size();
        NBV_CUDA_CHECK(cub::DeviceRadixSort::SortPairs(sort_temp_.get(), temp, keys_in_.get(), keys_out_.get(),
                                                       vals_in_.get(), vals_out_.get(), n, 0, sort_bits_, stream_));
        break;
      }
      case 2:
        reorderKernel<<<blocks(n), kBlock, 0, stream_>>>(keys_out_.get(), vals_out_.get(), pos_.get(), vel_.get(),
                                                        col_.get(), spos_.get(), svel_.get(), scol_.get(),
                                                        p_start_.get(), p_stop_.get(), sentinel_, n);
        break;
      default:
        groupStepKernel<1><<<blocks(n), kBlock, 0, stream_>>>(
            tables(spos_.get(), svel_.get()), scol_.get(), geo_.step,
            StepOutputs{pos_.get(), vel_.get(), col_.get(), gain_.get(), sums_.get(), geo_.gain, keys_in_.get(),
                        vals_in_.get(), sentinel_, nullptr, nullptr, nullptr, nullptr},
            n);
    }
  }

  cudaGraphExec_t capture(std::uint32_t steps) {
    cudaGraph_t graph;
    NBV_CUDA_CHECK(cudaStreamBeginCapture(stream_, cudaStreamCaptureModeThreadLocal));
    for (std::uint32_t s = 0; s < steps; ++s) {
      for (int k = 0; k < static_cast<int>(stage_names_.size()); ++k) launchStage(k);
      advancePhase();
    }
    NBV_CUDA_CHECK(cudaStreamEndCapture(stream_, &graph));
    cudaGraphExec_t exec;
    NBV_CUDA_CHECK(cudaGraphInstantiate(&exec, graph, 0));
    NBV_CUDA_CHECK(cudaGraphDestroy(graph));
    return exec;
  }

  void dropGraphs() {
    if (batch_graph_) cudaGraphExecDestroy(batch_graph_);
    batch_graph_ = nullptr;
    for (cudaGraphExec_t& g : single_graph_) {
      if (g) cudaGraphExecDestroy(g);
      g = nullptr;
    }
  }

  std::string name_;
  cudaStream_t stream_ = nullptr;
  std::size_t bytes_ = 0;
  std::uint32_t sentinel_ = 0;
  std::size_t held_colliders_ = 0;
  int sort_bits_ = 0;
  bool small_sort_ = false;
  bool cell_lists_ = false;
  int lane_shift_ = 0;   ///< log2 of the lanes per particle of the step kernel
  int phase_ = 0;        ///< step number mod phases(): which State and cell-list set are current
  int batch_phase_ = 0;  ///< the phase batch_graph_ was captured in
  bool lists_stale_ = true;  ///< the particles moved outside a step: refill before the next
  std::vector<std::string> stage_names_;
  DeviceArray<Float4> pos_, vel_, col_, spos_, svel_, scol_;
  DeviceArray<std::uint32_t> keys_in_, vals_in_, keys_out_, vals_out_;
  DeviceArray<std::uint32_t> p_start_, p_stop_, c_start_, c_stop_;
  DeviceArray<Float4> coll_raw_, coll_sorted_;
  DeviceArray<Half4> coll_half_;
  DeviceArray<std::uint32_t> ckeys_in_, cvals_in_, ckeys_out_, cvals_out_;
  DeviceArray<std::uint32_t> gain_;
  DeviceArray<float> sums_;
  DeviceArray<ColumnSpan> columns_d_;
  DeviceArray<std::uint32_t> list_[kCellListSets], list_count_[kCellListSets], overflows_;
  DeviceArray<std::uint32_t> compact_count_;
  PinnedSnapshot snapshot_;
  cudaEvent_t snapshot_ready_ = nullptr;
  bool snapshot_taken_ = false;  ///< snapshotGain() was called since resetGain()
  DeviceArray<unsigned char> sort_temp_;
  DeviceArray<unsigned char> sort_scratch_;  ///< the collider sort's temporary storage
  cudaGraphExec_t batch_graph_ = nullptr, single_graph_[kPhases] = {};
};

}  // namespace

std::unique_ptr<GeneratorBase> makeCudaGenerator(const SimulationParams& params, const Box& box) {
  return std::make_unique<CudaGenerator>(params, box);
}

}  // namespace nbv::detail
