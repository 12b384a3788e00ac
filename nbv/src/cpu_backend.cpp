// The CPU backend: the same per-particle step (physics.hpp) over std::threads. Deterministic
// for a seed at any thread count: the sort key breaks ties by index, each particle's new
// state depends only on the previous sorted state, and floor hits are added to G_IG in
// particle order after the parallel pass (so no hit is lost and the float sums are exact
// repeats).
#include <algorithm>
#include <chrono>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <thread>

#include "generator_base.hpp"
#include "parallel/parallel_for.hpp"

namespace nbv::detail {
namespace {

constexpr std::uint32_t kEmpty = Tables::kEmpty;

class CpuGenerator final : public GeneratorBase {
 public:
  CpuGenerator(const SimulationParams& params, const Box& box)
      : GeneratorBase(params, box),
        threads_(params.cpu_threads ? params.cpu_threads
                                    : std::max(1u, std::thread::hardware_concurrency())) {
    const std::uint32_t n = params.particle_count;
    pos_.resize(n);
    vel_.resize(n);
    col_.resize(n);
    spos_.resize(n);
    svel_.resize(n);
    scol_.resize(n);
    keys_.resize(n);
    hits_.resize(n);
    const std::size_t keys = geo_.hash.keyCount();
    p_start_.assign(keys, kEmpty);
    p_stop_.assign(keys, 0);
    c_start_.assign(keys, kEmpty);
    c_stop_.assign(keys, 0);
    gain_.assign(geo_.gain.cellCount(), 0);
    sums_.assign(std::size_t(geo_.gain.cellCount()) * 3, 0.f);
    for (std::uint32_t i = 0; i < n; ++i) spawnParticle(geo_.step, geo_.hash.geom, nullptr, i, 0, pos_[i], vel_[i], col_[i]);
  }

  std::string backendName() const override { return "cpu"; }
  std::size_t deviceBytes() const override {
    return estimateMemory(params_, box_, colliders_.size()).total();
  }

  std::vector<std::pair<std::string, double>> runSteps(int steps) override {
    std::fill(std::begin(stage_ms_), std::end(stage_ms_), 0.0);
    for (int s = 0; s < steps; ++s) simulate(1);
    std::vector<std::pair<std::string, double>> out;
    double total = 0;
    for (int k = 0; k < kStages; ++k) {
      out.emplace_back(kStageNames[k], stage_ms_[k] / steps);
      total += stage_ms_[k] / steps;
    }
    out.emplace_back("total", total);
    return out;
  }

  std::vector<Eigen::Vector3f> particleSample(std::size_t max_count) const override {
    return sampleById(pos_, max_count);
  }

 protected:
  void uploadColliders(const std::vector<Float4>&) override {
    if (const ColumnSpan* columns = columnsOrNull()) {
      for (std::size_t i = 0; i < pos_.size(); ++i) pourAgainIfFresh(geo_.step, geo_.hash.geom, columns, pos_[i], vel_[i], col_[i]);
    }
    // The collider hash is rebuilt only here, when the colliders change.
    const std::vector<Float4>& all = colliders_.points();
    std::vector<std::uint64_t> keys;
    sortByCell(geo_.hash, all.data(), std::uint32_t(all.size()), threads_, keys, c_start_, c_stop_,
               c_occupied_);
    sorted_colliders_.resize(all.size());
    for (std::size_t i = 0; i < keys.size(); ++i) sorted_colliders_[i] = all[keys[i] & 0xffffffffu];
    if (params_.half_precision_colliders) {
      half_colliders_.resize(all.size());
      for (std::size_t i = 0; i < all.size(); ++i) half_colliders_[i] = toHalf(sorted_colliders_[i], halfOrigin(box_));
    }
  }

  void resetGain() override {
    std::fill(gain_.begin(), gain_.end(), 0u);
    std::fill(sums_.begin(), sums_.end(), 0.f);
  }

  void simulate(std::uint32_t steps) override {
    for (std::uint32_t s = 0; s < steps; ++s) step();
  }

  std::vector<CellGain> readGain() const override {
    std::vector<CellGain> out;
    for (std::uint32_t c = 0; c < gain_.size(); ++c) {
      if (gain_[c] != 0) out.push_back(CellGain{c, gain_[c], sums_[3 * c], sums_[3 * c + 1], sums_[3 * c + 2]});
    }
    return out;
  }

 private:
  static constexpr int kStages = 3;
  static constexpr const char* kStageNames[kStages] = {"hash_sort", "reorder", "collide_integrate"};

  void step() {
    using clock = std::chrono::steady_clock;
    auto t0 = clock::now();
    const auto lap = [&](int stage) {
      const auto t1 = clock::now();
      stage_ms_[stage] += std::chrono::duration<double, std::milli>(t1 - t0).count();
      t0 = t1;
    };
    const std::uint32_t n = params_.particle_count;
    sortByCell(geo_.hash, pos_.data(), n, threads_, keys_, p_start_, p_stop_, occupied_);
    lap(0);
    for (std::uint32_t i = 0; i < n; ++i) {
      const std::uint32_t src = std::uint32_t(keys_[i] & 0xffffffffu);
      spos_[i] = pos_[src];
      svel_[i] = vel_[src];
      scol_[i] = col_[src];
    }
    lap(1);
    
    const Tables t{geo_.hash, spos_.data(), svel_.data(), p_start_.data(), p_stop_.data(),
                   sorted_colliders_.data(),
                   params_.half_precision_colliders ? half_colliders_.data() : nullptr,
                   halfOrigin(box_), c_start_.data(), c_stop_.data(), columnsOrNull(),
                   nullptr, nullptr, 0};
    parallel::parallelForChunks(n, int(parallel::workerCount(int(threads_), n, 1024)), [&](std::size_t b, std::size_t e) {
      for (std::uint32_t i = b; i < e; ++i) {
        hits_[i] = stepParticle(t, scol_.data(), i, geo_.step, pos_[i], vel_[i], col_[i]);
      }
    });
    for (const FloorHit& h : hits_) {
      if (!h.counted) continue;
      const std::uint32_t cell = geo_.gain.linearIndex(geo_.gain.cellOf(h.point.x, h.point.y, h.point.z));
      if (cell == GridGeometry::kOutside) continue;
      ++gain_[cell];
      sums_[3 * cell] += h.point.x;
      sums_[3 * cell + 1] += h.point.y;
      sums_[3 * cell + 2] += h.point.z;
    }
    lap(2);
  }

  std::uint32_t threads_;
  std::vector<Float4> pos_, vel_, col_, spos_, svel_, scol_, sorted_colliders_;
  std::vector<Half4> half_colliders_;
  std::vector<std::uint64_t> keys_;
  std::vector<FloorHit> hits_;
  std::vector<std::uint32_t> p_start_, p_stop_, c_start_, c_stop_, occupied_, c_occupied_;
  std::vector<std::uint32_t> gain_;
  std::vector<float> sums_;
  double stage_ms_[kStages] = {};
};

}  // namespace

void requireTablesFit(const MemoryEstimate& need, const char* what, const char* advice) {
  const std::size_t free = availableHostMemory();
  if (free == 0 || need.total() <= free) return;
  std::ostringstream msg;
  msg << what << " need " << need.total() / 1048576 << " MiB (particles " << need.particles / 1048576
      << ", spatial hash " << need.hash_tables / 1048576 << ", gain grid " << need.gain_grid / 1048576
      << ") but the host has " << free / 1048576 << " MiB available: " << advice;
  throw std::runtime_error(msg.str());
}

std::unique_ptr<GeneratorBase> makeCpuGenerator(const SimulationParams& params, const Box& box) {
  // The tables are allocated up front: refuse, with the numbers, what the host cannot hold,
  // rather than be killed for memory (or swap for minutes) midway.
  requireTablesFit(estimateBoxMemory(params, box, 0, Backend::Cpu), "nbv cpu: the simulation tables",
                   "use a smaller box, larger hash_cell_size / gain cells, or fewer particles");
  return std::make_unique<CpuGenerator>(params, box);
}

}  // namespace nbv::detail

namespace nbv {

std::size_t availableHostMemory() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  std::size_t kib = 0;
  while (meminfo >> key >> kib) {
    if (key == "MemAvailable:") return kib * 1024;
    meminfo.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
  }
  return 0;
}

}  // namespace nbv
