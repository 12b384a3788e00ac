#include "generator_base.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

namespace nbv::detail {

GeneratorBase::GeneratorBase(const SimulationParams& params, const Box& box)
    : params_(params), box_(box), geo_(makeGeometry(params, box)),
      colliders_(geo_.hash, colliderMinDistance(params), params.cpu_threads),
      column_extremes_(geo_.hash),
      columns_(columnSpans(geo_.hash, column_extremes_, params, box)) {}

void GeneratorBase::addColliders(const std::vector<Eigen::Vector3f>& points) {
  const std::vector<Float4> added = colliders_.add(points);
  if (added.empty()) return;
  open_columns_.clear();
  if (params_.skip_free_fall) {
    column_extremes_.add(geo_.hash, added);
    columns_ = columnSpans(geo_.hash, column_extremes_, params_, box_);
  }
  uploadColliders(added);
}

NbvResult GeneratorBase::run(const Eigen::Vector3f& vehicle_position) {
  const auto start = std::chrono::steady_clock::now();
  SimulatedRound round = simulateRound();
  NbvResult result;
  // View positions only for the ranking that is returned: each costs collider look-ups at
  // every height tried, and the convergence rule needs the gaps alone.
  result.viewpoints = placeViewpoints(round.gaps, params_, box_, colliders_, vehicle_position);
  result.steps = static_cast<int>(round.steps);
  result.converged = round.converged;
  result.gain_events = round.gain_events;
  result.backend = backendName();
  result.compute_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  result.device_bytes = deviceBytes();
  result.colliders = colliders_.size();
  result.cell_list_overflows = cellListOverflows();
  return result;
}

SimulatedRound GeneratorBase::simulateRound() {
  const auto start = std::chrono::steady_clock::now();
  const auto elapsedMs = [&] {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  };
  resetGain();
  const std::uint32_t budget = stepBudget();
  if (!params_.count_open_edges && open_columns_.empty()) open_columns_ = openColumns(geo_.gain, colliders_.points(), params_);
  ConvergenceTracker tracker(params_);
  SimulatedRound round;
  const bool timed = params_.max_time_ms > 0 && params_.fall_steps_factor == 0.f;
  const auto outOfTime = [&] { return timed && elapsedMs() >= params_.max_time_ms; };
  // `queued` steps are on their way; `steps` were simulated when the gain being ranked was
  // taken. A backend that queues its steps gets the next interval before the host ranks a
  // check, so that the device runs on meanwhile; where the ranking converges, that interval
  // still runs, into the particles' state (the next round starts from there).
  std::uint32_t steps = 0, queued = 0;
  // With a time budget an interval goes in chunks, so that a slow backend (100 CPU steps can
  // take a second) stops near the budget, not a whole interval past it. A backend that queues
  // its steps returns at once: its chunks are whole batches. Another takes one step to learn
  // its pace, then no more steps than the time left holds at the pace of the chunk before.
  double ms_per_step = 0.0;
  const auto chunkSteps = [&](std::uint32_t left) -> std::uint32_t {
    if (!timed) return left;
    if (queuesSteps()) return std::min(left, kStepBatch);
    if (ms_per_step <= 0.0) return 1;
    const double fit = std::floor((params_.max_time_ms - elapsedMs()) / ms_per_step);
    return std::min(left, static_cast<std::uint32_t>(std::clamp(fit, 1.0, double(kStepBatch))));
  };
  const auto queueInterval = [&] {
    const std::uint32_t n = std::min(params_.check_interval, budget - queued);
    for (std::uint32_t done = 0; done < n && !(done > 0 && outOfTime());) {
      const std::uint32_t k = chunkSteps(n - done);
      const double t0 = elapsedMs();
      simulate(k);
      ms_per_step = (elapsedMs() - t0) / k;
      done += k;
      queued += k;
    }
  };
  queueInterval();
  while (true) {
    steps = queued;
    snapshotGain();
    const bool ahead = queuesSteps() && queued < budget;
    if (ahead) queueInterval();
    round.cells = readGain();
    if (!params_.count_open_edges) dropOpenColumns(round.cells, geo_.gain, open_columns_);
    std::uint64_t events = 0;
    for (const CellGain& c : round.cells) events += c.count;
    round.gain_events = events;
    round.gaps = rankGaps(round.cells, params_);
    if (tracker.update(round.gaps, events)) {
      round.converged = true;
      break;
    }
    if (outOfTime() || steps >= budget) break;
    if (!ahead) queueInterval();
  }
  round.steps = steps;
  return round;
}

std::uint32_t GeneratorBase::stepBudget() const {
  if (params_.fall_steps_factor == 0.f) return params_.max_steps;
  const float fall = std::ceil(params_.fall_steps_factor * float(fallSteps(boxDrop(), params_)));
  return std::clamp(static_cast<std::uint32_t>(fall), std::min(params_.min_fall_steps, params_.max_steps), params_.max_steps);
}

float GeneratorBase::boxDrop() const {
  const float height = box_.max.z() - box_.min.z();
  if (!params_.skip_free_fall) return height;
  std::vector<float> drops;
  for (const ColumnSpan& c : columns_)
    if (std::isfinite(c.bottom)) drops.push_back(c.top - c.bottom);
  if (drops.empty()) return height;
  const auto at = drops.begin() + std::ptrdiff_t(0.9 * double(drops.size() - 1));
  std::nth_element(drops.begin(), at, drops.end());
  return *at;
}

std::vector<GainCell> GeneratorBase::gainCells() const {
  std::vector<GainCell> out;
  for (const CellGain& c : readGain()) {
    const std::uint32_t nx = geo_.gain.dims[0], ny = geo_.gain.dims[1];
    const std::uint32_t x = c.cell % nx, y = (c.cell / nx) % ny, z = c.cell / (nx * ny);
    out.push_back(GainCell{Eigen::Vector3f(geo_.gain.origin[0] + (x + 0.5f) * geo_.gain.cell[0],
                                           geo_.gain.origin[1] + (y + 0.5f) * geo_.gain.cell[1],
                                           geo_.gain.origin[2] + (z + 0.5f) * geo_.gain.cell[2]),
                           c.count});
  }
  return out;
}

std::vector<Eigen::Vector3f> sampleById(std::vector<Float4> particles, std::size_t max_count) {
  std::sort(particles.begin(), particles.end(), [](const Float4& a, const Float4& b) { return a.w < b.w; });
  std::vector<Eigen::Vector3f> out;
  const std::size_t stride = std::max<std::size_t>(1, particles.size() / std::max<std::size_t>(1, max_count));
  for (std::size_t i = 0; i < particles.size() && out.size() < max_count; i += stride) {
    out.emplace_back(particles[i].x, particles[i].y, particles[i].z);
  }
  return out;
}

}  // namespace nbv::detail
