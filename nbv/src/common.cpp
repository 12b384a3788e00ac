#include "common.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>

#include "nbv/cuda_device.hpp"

namespace nbv {

namespace {

[[noreturn]] void badField(const char* field, double value, const char* rule) {
  std::ostringstream msg;
  msg << "nbv::SimulationParams." << field << " = " << value << ": " << rule;
  throw std::invalid_argument(msg.str());
}

void requirePositive(const char* field, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) badField(field, value, "must be a finite number > 0");
}

void requireNonNegative(const char* field, double value) {
  if (!(value >= 0.0) || !std::isfinite(value)) badField(field, value, "must be a finite number >= 0");
}

float maxDisplacement(const SimulationParams& p) { return p.max_displacement_fraction * p.particle_radius; }

float hashCellSize(const SimulationParams& p) {
  const float need = std::max(2.f * p.particle_radius, p.particle_radius + p.collider_radius);
  return p.hash_cell_size > 0.f ? p.hash_cell_size : need;
}

}  // namespace

float colliderMinDistance(const SimulationParams& p) {
  if (p.collider_min_distance > 0.f) return p.collider_min_distance;
  return 2.f * p.particle_radius - 2.f * maxDisplacement(p);
}

void validate(const SimulationParams& p, const Box& box) {
  for (int a = 0; a < 3; ++a) {
    if (!box.min.allFinite() || !box.max.allFinite() || !(box.max[a] > box.min[a])) {
      std::ostringstream msg;
      msg << "nbv::Box: max must exceed min on every axis (axis " << "xyz"[a] << ": min "
          << box.min[a] << ", max " << box.max[a] << ")";
      throw std::invalid_argument(msg.str());
    }
  }
  requirePositive("particle_radius", p.particle_radius);
  if (p.particle_count == 0) badField("particle_count", 0, "must be > 0");
  if (p.particle_count > (1u << 24)) badField("particle_count", p.particle_count, "must be <= 2^24 (ids are stored in a float)");
  requireNonNegative("spawn_speed", p.spawn_speed);
  requireNonNegative("collider_radius", p.collider_radius);
  requireNonNegative("collider_min_distance", p.collider_min_distance);
  requirePositive("spring", p.spring);
  requireNonNegative("particle_damping", p.particle_damping);
  requireNonNegative("collider_damping", p.collider_damping);
  requireNonNegative("shear", p.shear);
  requireNonNegative("attraction", p.attraction);
  requirePositive("timestep", p.timestep);
  requireNonNegative("gravity", p.gravity);
  requireNonNegative("global_damping", p.global_damping);
  if (!(p.wall_restitution >= 0.f && p.wall_restitution <= 1.f)) badField("wall_restitution", p.wall_restitution, "must be in [0, 1]");
  if (!(p.max_displacement_fraction > 0.f && p.max_displacement_fraction < 1.f)) {
    badField("max_displacement_fraction", p.max_displacement_fraction, "must be in (0, 1)");
  }
  // Explicit integration of the contact spring is stable only for sqrt(k)*dt well below 2.
  if (std::sqrt(p.spring) * p.timestep > 1.f) {
    badField("spring", p.spring, "too stiff for the timestep: sqrt(spring) * timestep must be <= 1");
  }
  const float d = colliderMinDistance(p);
  if (!(d > 0.f) || d >= 2.f * p.particle_radius) {
    badField("collider_min_distance", d, "must be in (0, 2 * particle_radius): wider spacing lets particles through");
  }
  requireNonNegative("free_fall_clearance", p.free_fall_clearance);
  if (p.skip_free_fall && p.free_fall_clearance < 4.f * p.particle_radius) {
    badField("free_fall_clearance", p.free_fall_clearance, "must be >= 4 * particle_radius: the pour layer (2r thick) would start in contact");
  }
  requireNonNegative("free_fall_reach", p.free_fall_reach);
  requireNonNegative("hash_cell_size", p.hash_cell_size);
  const float need = std::max(2.f * p.particle_radius, p.particle_radius + p.collider_radius);
  if (p.hash_cell_size > 0.f && p.hash_cell_size < need) {
    badField("hash_cell_size", p.hash_cell_size, "must be >= the contact distance (2 * particle_radius and particle_radius + collider_radius), else contacts are missed");
  }
  if (p.lanes_per_particle > 32 || (p.lanes_per_particle & (p.lanes_per_particle - 1)) != 0) {
    badField("lanes_per_particle", p.lanes_per_particle, "must be 0 (automatic) or 1, 2, 4, 8, 16 or 32");
  }
  requirePositive("gain_cell_horizontal", p.gain_cell_horizontal);
  requirePositive("gain_cell_vertical", p.gain_cell_vertical);
  if (p.max_steps == 0) badField("max_steps", 0, "must be > 0");
  requireNonNegative("max_time_ms", p.max_time_ms);
  if (p.check_interval == 0) badField("check_interval", 0, "must be > 0");
  requireNonNegative("convergence_tolerance", p.convergence_tolerance);
  if (p.stable_checks == 0) badField("stable_checks", 0, "must be > 0");
  if (p.max_viewpoints == 0) badField("max_viewpoints", 0, "must be > 0");
  if (p.candidate_cells == 0) badField("candidate_cells", 0, "must be > 0");
  requireNonNegative("merge_radius", p.merge_radius);
  requireNonNegative("view_lift", p.view_lift);
  if (!(p.view_lift_max >= p.view_lift)) badField("view_lift_max", p.view_lift_max, "must be >= view_lift");
  requireNonNegative("view_standoff", p.view_standoff);
  requireNonNegative("view_clearance", p.view_clearance);
  // Grid sizes: the keys must fit 32 bits (and the tables memory).
  const Eigen::Vector3f ext = box.max - box.min;
  const double cells = std::ceil(ext.x() / hashCellSize(p)) * std::ceil(ext.y() / hashCellSize(p)) *
                       std::ceil(ext.z() / hashCellSize(p));
  if (cells > double(1u << 30)) badField("hash_cell_size", hashCellSize(p), "gives more than 2^30 spatial-hash cells for the box");
  if (p.cell_order == CellOrder::Morton) {
    // Morton keys pad every axis to a power of two (HashGrid::keyCount): up to 8x the cells.
    double keys = 1.0;
    for (int a = 0; a < 3; ++a) keys *= std::exp2(std::ceil(std::log2(std::max(1.0, double(std::ceil(ext[a] / hashCellSize(p)))))));
    if (keys > double(1u << 30)) {
      badField("hash_cell_size", hashCellSize(p), "with cell_order morton (each axis padded to a power of two) gives more than 2^30 spatial-hash keys for the box");
    }
  }
  const double gain = std::ceil(ext.x() / p.gain_cell_horizontal) * std::ceil(ext.y() / p.gain_cell_horizontal) *
                      std::ceil(ext.z() / p.gain_cell_vertical);
  if (gain > double(1u << 30)) badField("gain_cell_horizontal", p.gain_cell_horizontal, "gives more than 2^30 gain cells for the box");
}

namespace detail {

Geometry makeGeometry(const SimulationParams& p, const Box& box) {
  Geometry g{};
  const float cell = hashCellSize(p);
  const float gain[3] = {p.gain_cell_horizontal, p.gain_cell_horizontal, p.gain_cell_vertical};
  for (int a = 0; a < 3; ++a) {
    const float ext = box.max[a] - box.min[a];
    g.hash.geom.origin[a] = box.min[a];
    g.hash.geom.cell[a] = cell;
    g.hash.geom.dims[a] = std::max(1, static_cast<int>(std::ceil(ext / cell)));
    g.hash.bits[a] = bitsFor(static_cast<std::uint32_t>(g.hash.geom.dims[a] - 1));
    g.gain.origin[a] = box.min[a];
    g.gain.cell[a] = gain[a];
    g.gain.dims[a] = std::max(1, static_cast<int>(std::ceil(ext / gain[a])));
    g.step.lo[a] = box.min[a];
    g.step.hi[a] = box.max[a];
  }
  g.hash.morton = p.cell_order == CellOrder::Morton;
  StepConstants& s = g.step;
  s.dt = p.timestep;
  s.gravity_dv = p.gravity * p.timestep;
  s.damping_factor = std::exp(-p.global_damping * p.timestep);
  s.r = p.particle_radius;
  s.particle_contact = 2.f * p.particle_radius;
  s.collider_contact = p.particle_radius + p.collider_radius;
  s.spring = p.spring;
  s.particle_damping = p.particle_damping;
  s.collider_damping = p.collider_damping;
  s.shear = p.shear;
  s.attraction = p.attraction;
  s.restitution = p.wall_restitution;
  s.max_displacement = maxDisplacement(p);
  s.spawn_speed = p.spawn_speed;
  const auto columns = [&](int a) {
    const float span = box.max[a] - box.min[a] - 2.2f * p.particle_radius;  // jitter stays inside
    return std::max(1u, static_cast<std::uint32_t>(span / (2.02f * p.particle_radius)) + 1u);
  };
  s.lattice_nx = columns(0);
  s.lattice_ny = columns(1);
  s.seed_lo = static_cast<std::uint32_t>(p.seed);
  s.seed_hi = static_cast<std::uint32_t>(p.seed >> 32);
  return g;
}

void sortByCell(const HashGrid& grid, const Float4* points, std::uint32_t n, std::uint32_t threads,
                std::vector<std::uint64_t>& keys, std::vector<std::uint32_t>& start,
                std::vector<std::uint32_t>& stop, std::vector<std::uint32_t>& occupied) {
  keys.resize(n);
  parallelFor(n, threads, [&](std::uint32_t b, std::uint32_t e) {
    for (std::uint32_t i = b; i < e; ++i) {
      keys[i] = (std::uint64_t(grid.keyOf(points[i].x, points[i].y, points[i].z)) << 32) | i;
    }
  });
  std::sort(keys.begin(), keys.end());
  for (std::uint32_t key : occupied) start[key] = Tables::kEmpty;
  occupied.clear();
  for (std::uint32_t i = 0; i < n; ++i) {
    const auto key = std::uint32_t(keys[i] >> 32);
    if (key == GridGeometry::kOutside) break;
    if (i == 0 || std::uint32_t(keys[i - 1] >> 32) != key) {
      start[key] = i;
      occupied.push_back(key);
    }
    stop[key] = i + 1;
  }
}

// ---- colliders -------------------------------------------------------------------------

std::vector<Float4> ColliderSet::add(const std::vector<Eigen::Vector3f>& points) {
  std::vector<Float4> added;
  for (const Eigen::Vector3f& q : points) {
    if (!q.allFinite()) continue;
    const std::uint32_t cell = grid_.geom.linearIndex(grid_.geom.cellOf(q.x(), q.y(), q.z()));
    if (cell == GridGeometry::kOutside) continue;
    const Float3 p{q.x(), q.y(), q.z()};
    if (anyWithin(p, min_distance_)) continue;
    cells_[cell].push_back(static_cast<std::uint32_t>(points_.size()));
    points_.push_back(Float4{p.x, p.y, p.z, 0.f});
    added.push_back(points_.back());
  }
  return added;
}

bool ColliderSet::anyWithin(const Float3& p, float radius) const {
  const GridGeometry& g = grid_.geom;
  const Cell c = g.cellOf(p.x, p.y, p.z);
  const int reach[3] = {static_cast<int>(std::ceil(radius / g.cell[0])),
                        static_cast<int>(std::ceil(radius / g.cell[1])),
                        static_cast<int>(std::ceil(radius / g.cell[2]))};
  for (int z = c.z - reach[2]; z <= c.z + reach[2]; ++z) {
    for (int y = c.y - reach[1]; y <= c.y + reach[1]; ++y) {
      for (int x = c.x - reach[0]; x <= c.x + reach[0]; ++x) {
        const std::uint32_t idx = g.linearIndex(Cell{x, y, z});
        if (idx == GridGeometry::kOutside) continue;
        const auto it = cells_.find(idx);
        if (it == cells_.end()) continue;
        for (std::uint32_t j : it->second) {
          const Float3 d = xyz(points_[j]) - p;
          if (dot(d, d) < radius * radius) return true;
        }
      }
    }
  }
  return false;
}

bool ColliderSet::isFree(const Float3& p, float radius) const { return !anyWithin(p, radius); }

// ---- free fall ---------------------------------------------------------------------------

namespace {

/// Running max (or min, with `better`) over a window of +-reach along one axis of a 2-D grid.
template <class Better>
void dilate(std::vector<float>& v, int nx, int ny, int reach, bool along_x, Better better) {
  const std::vector<float> in = v;
  for (int y = 0; y < ny; ++y) {
    for (int x = 0; x < nx; ++x) {
      float best = in[std::size_t(y) * nx + x];
      for (int k = -reach; k <= reach; ++k) {
        const int xx = along_x ? x + k : x, yy = along_x ? y : y + k;
        if (xx < 0 || yy < 0 || xx >= nx || yy >= ny) continue;
        const float o = in[std::size_t(yy) * nx + xx];
        if (better(o, best)) best = o;
      }
      v[std::size_t(y) * nx + x] = best;
    }
  }
}

}  // namespace

ColumnExtremes::ColumnExtremes(const HashGrid& grid)
    : high(std::size_t(grid.geom.dims[0]) * grid.geom.dims[1], -std::numeric_limits<float>::infinity()),
      low(high.size(), std::numeric_limits<float>::infinity()) {}

void ColumnExtremes::add(const HashGrid& grid, const std::vector<Float4>& colliders) {
  const GridGeometry& g = grid.geom;
  const int nx = g.dims[0], ny = g.dims[1];
  for (const Float4& q : colliders) {
    const Cell c = g.cellOf(q.x, q.y, q.z);
    if (c.x < 0 || c.y < 0 || c.x >= nx || c.y >= ny) continue;
    const std::size_t k = std::size_t(c.y) * nx + c.x;
    high[k] = std::max(high[k], q.z);
    low[k] = std::min(low[k], q.z);
  }
}

std::vector<ColumnSpan> columnSpans(const HashGrid& grid, const ColumnExtremes& extremes,
                                    const SimulationParams& p, const Box& box) {
  const GridGeometry& g = grid.geom;
  const int nx = g.dims[0], ny = g.dims[1];
  const float none_low = std::numeric_limits<float>::infinity();
  std::vector<float> high = extremes.high, low = extremes.low;
  const int reach = static_cast<int>(std::ceil(p.free_fall_reach / g.cell[0]));
  const auto greater = [](float a, float b) { return a > b; };
  const auto less = [](float a, float b) { return a < b; };
  for (bool along_x : {true, false}) {
    dilate(high, nx, ny, reach, along_x, greater);
    dilate(low, nx, ny, reach, along_x, less);
  }
  std::vector<ColumnSpan> spans(high.size());
  for (std::size_t k = 0; k < spans.size(); ++k) {
    const bool near = low[k] < none_low;
    spans[k].top = near ? std::min(box.max.z() - p.particle_radius, high[k] + p.free_fall_clearance) : box.max.z();
    spans[k].bottom = near ? low[k] - p.free_fall_clearance : none_low;
  }
  return spans;
}

// ---- NBV extraction ----------------------------------------------------------------------

namespace {

/// The view position: set back toward the vehicle, lifted above the gap to the first height
/// with view_clearance free of colliders (inside b); false when the column has none.
bool placeView(const Eigen::Vector3f& gap, const SimulationParams& p, const Box& box,
               const ColliderSet& colliders, const Eigen::Vector3f& vehicle, Viewpoint& vp) {
  Eigen::Vector2f toward = (vehicle - gap).head<2>();
  toward = toward.norm() > 1e-3f ? toward.normalized() : Eigen::Vector2f(-1.f, 0.f);
  const Eigen::Vector2f xy = gap.head<2>() + p.view_standoff * toward;
  const float step = 0.5f;
  for (float lift = p.view_lift; lift <= p.view_lift_max + 1e-4f; lift += step) {
    const Eigen::Vector3f v(xy.x(), xy.y(), gap.z() + lift);
    if ((v.array() < box.min.array()).any() || (v.array() > box.max.array()).any()) break;
    if (!colliders.isFree(Float3{v.x(), v.y(), v.z()}, p.view_clearance)) continue;
    vp.view_position = v;
    const Eigen::Vector2f look = gap.head<2>() - xy;
    vp.yaw = look.norm() > 1e-6f ? std::atan2(look.y(), look.x()) : 0.f;
    return true;
  }
  return false;
}

}  // namespace

std::vector<GapCluster> rankGaps(std::vector<CellGain> cells, const SimulationParams& p) {
  const auto better = [](const CellGain& a, const CellGain& b) {
    return a.count != b.count ? a.count > b.count : a.cell < b.cell;
  };
  const std::size_t k = std::min<std::size_t>(p.candidate_cells, cells.size());
  std::partial_sort(cells.begin(), cells.begin() + static_cast<std::ptrdiff_t>(k), cells.end(), better);
  struct Cluster {
    Eigen::Vector3f anchor;  // the mean contact of its best cell: merging is measured from here
    double gain, sx, sy, sz;
  };
  std::vector<Cluster> clusters;
  for (std::size_t i = 0; i < k; ++i) {
    const CellGain& c = cells[i];
    const Eigen::Vector3f mean(c.sx / float(c.count), c.sy / float(c.count), c.sz / float(c.count));
    auto it = std::find_if(clusters.begin(), clusters.end(),
                           [&](const Cluster& cl) { return (cl.anchor - mean).norm() < p.merge_radius; });
    if (it == clusters.end()) it = clusters.insert(clusters.end(), Cluster{mean, 0, 0, 0, 0});
    it->gain += c.count;
    it->sx += c.sx;
    it->sy += c.sy;
    it->sz += c.sz;
  }
  std::vector<GapCluster> gaps;
  for (const Cluster& cl : clusters) {
    gaps.push_back({cl.gain, Eigen::Vector3f(float(cl.sx / cl.gain), float(cl.sy / cl.gain), float(cl.sz / cl.gain))});
  }
  std::stable_sort(gaps.begin(), gaps.end(), [](const GapCluster& a, const GapCluster& b) { return a.gain > b.gain; });
  return gaps;
}

std::vector<Viewpoint> placeViewpoints(const std::vector<GapCluster>& gaps, const SimulationParams& p,
                                       const Box& box, const ColliderSet& colliders,
                                       const Eigen::Vector3f& vehicle) {
  std::vector<Viewpoint> out;
  for (const GapCluster& g : gaps) {
    if (out.size() >= p.max_viewpoints) break;
    Viewpoint vp;
    vp.gap = g.gap;
    if (!placeView(vp.gap, p, box, colliders, vehicle, vp)) continue;  // no free view: dropped
    vp.gain = g.gain;
    vp.rank = static_cast<int>(out.size()) + 1;
    out.push_back(vp);
  }
  for (Viewpoint& vp : out) vp.normalized_gain = vp.gain / out.front().gain;
  return out;
}

bool ConvergenceTracker::update(const std::vector<GapCluster>& gaps, std::uint64_t gain_events) {
  // Compared by place, not by rank: two gaps of similar gain may swap ranks without the
  // ranking having changed. Each of the best max_viewpoints gaps of one check is looked up
  // among all gaps of the other, so that a gap crossing the cut at max_viewpoints changes
  // little; one with no counterpart at all counts its whole normalised gain as the change.
  const auto change = [&](const std::vector<GapCluster>& a, const std::vector<GapCluster>& b) {
    double worst = 0;
    const std::size_t top = std::min<std::size_t>(a.size(), params_.max_viewpoints);
    for (std::size_t i = 0; i < top; ++i) {
      const double g = a[i].gain / a.front().gain;
      double d = g;
      for (const GapCluster& w : b) {
        if ((a[i].gap - w.gap).norm() < params_.merge_radius) d = std::min(d, std::abs(g - w.gain / b.front().gain));
      }
      worst = std::max(worst, d);
    }
    return worst;
  };
  const bool stable = gain_events >= params_.min_gain_events && !gaps.empty() && !previous_.empty() &&
                      std::max(change(gaps, previous_), change(previous_, gaps)) <= params_.convergence_tolerance;
  stable_ = stable ? stable_ + 1 : 0;
  previous_ = gaps;
  return stable_ >= params_.stable_checks;
}

// ---- the round loop ----------------------------------------------------------------------

GeneratorBase::GeneratorBase(const SimulationParams& params, const Box& box)
    : params_(params), box_(box), geo_(makeGeometry(params, box)),
      colliders_(geo_.hash, colliderMinDistance(params)),
      column_extremes_(geo_.hash),
      columns_(columnSpans(geo_.hash, column_extremes_, params, box)) {}

void GeneratorBase::addColliders(const std::vector<Eigen::Vector3f>& points) {
  const std::vector<Float4> added = colliders_.add(points);
  if (added.empty()) return;
  if (params_.skip_free_fall) {
    column_extremes_.add(geo_.hash, added);
    columns_ = columnSpans(geo_.hash, column_extremes_, params_, box_);
  }
  uploadColliders(added);
}

NbvResult GeneratorBase::run(const Eigen::Vector3f& vehicle_position) {
  const auto start = std::chrono::steady_clock::now();
  const auto elapsedMs = [&] {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  };
  resetGain();
  ConvergenceTracker tracker(params_);
  NbvResult result;
  std::vector<GapCluster> gaps;
  const bool timed = params_.max_time_ms > 0;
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
    const std::uint32_t n = std::min(params_.check_interval, params_.max_steps - queued);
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
    const bool ahead = queuesSteps() && queued < params_.max_steps;
    if (ahead) queueInterval();
    std::vector<CellGain> cells = readGain();
    std::uint64_t events = 0;
    for (const CellGain& c : cells) events += c.count;
    result.gain_events = events;
    gaps = rankGaps(std::move(cells), params_);
    if (tracker.update(gaps, events)) {
      result.converged = true;
      break;
    }
    if (outOfTime() || steps >= params_.max_steps) break;
    if (!ahead) queueInterval();
  }
  // View positions only for the ranking that is returned: each costs collider look-ups at
  // every height tried, and the convergence rule needs the gaps alone.
  result.viewpoints = placeViewpoints(gaps, params_, box_, colliders_, vehicle_position);
  result.steps = static_cast<int>(steps);
  result.backend = backendName();
  result.compute_ms = elapsedMs();
  result.device_bytes = deviceBytes();
  result.colliders = colliders_.size();
  result.cell_list_overflows = cellListOverflows();
  return result;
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

void parallelFor(std::uint32_t n, std::uint32_t threads,
                 const std::function<void(std::uint32_t, std::uint32_t)>& body) {
  threads = std::max(1u, std::min(threads, n / 1024 + 1));
  if (threads == 1) {
    body(0, n);
    return;
  }
  std::vector<std::thread> pool;
  const std::uint32_t chunk = (n + threads - 1) / threads;
  for (std::uint32_t t = 1; t < threads; ++t) {
    const std::uint32_t b = std::min(n, t * chunk), e = std::min(n, b + chunk);
    pool.emplace_back(body, b, e);
  }
  body(0, std::min(n, chunk));
  for (std::thread& th : pool) th.join();
}

}  // namespace detail

MemoryEstimate estimateMemory(const SimulationParams& p, const Box& box, std::size_t colliders, Backend backend) {
  const detail::Geometry g = detail::makeGeometry(p, box);
  MemoryEstimate m;
  const std::size_t n = p.particle_count;
  m.particles = n * (2 * 3 * sizeof(Float4) + 4 * sizeof(std::uint32_t));
  m.colliders = colliders * (sizeof(Float4) + 4 * sizeof(std::uint32_t)) +
                std::size_t(g.hash.geom.dims[0]) * g.hash.geom.dims[1] * sizeof(ColumnSpan);
  m.hash_tables = std::size_t(g.hash.keyCount()) * 4 * sizeof(std::uint32_t);
  m.gain_grid = std::size_t(g.gain.cellCount()) * (sizeof(std::uint32_t) + 3 * sizeof(float));
  m.scratch = n * 2 * sizeof(std::uint32_t) + colliders * 2 * sizeof(std::uint32_t) +
              std::size_t(1 << 16) * sizeof(detail::CellGain) + (1 << 20);
  if (backend == Backend::Cuda && p.particle_count <= p.cell_list_max_particles) {
    m.cell_lists = detail::kCellListSets * std::size_t(g.hash.keyCount()) * (kCellListCapacity + 1) * sizeof(std::uint32_t);
  }
  return m;
}

std::unique_ptr<NbvGenerator> NbvGenerator::create(Backend backend, const SimulationParams& params,
                                                   const Box& box) {
  validate(params, box);
  const bool device = queryCudaDevice().has_value();
  if (backend == Backend::Cuda && !device) {
    throw std::runtime_error(cudaBackendBuilt() ? "nbv: backend cuda asked for, but no CUDA device answers"
                                                : "nbv: backend cuda asked for, but this build has no CUDA backend (NBV_CUDA=OFF)");
  }
#ifdef NBV_HAVE_CUDA
  if (backend == Backend::Cuda || (backend == Backend::Auto && device)) {
    return detail::makeCudaGenerator(params, box);
  }
#endif
  return detail::makeCpuGenerator(params, box);
}

}  // namespace nbv
