#include "colliders.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "parallel/parallel_for.hpp"

namespace nbv::detail {

std::uint32_t ColliderSet::cellOf(const Eigen::Vector3f& q) const {
  if (!q.allFinite()) return GridGeometry::kOutside;
  return grid_.geom.linearIndex(grid_.geom.cellOf(q.x(), q.y(), q.z()));
}

std::vector<Float4> ColliderSet::add(const std::vector<Eigen::Vector3f>& points) {
  if (points.size() >= kSlabbedBatch) return addInSlabs(points);
  std::vector<Float4> added;
  for (const Eigen::Vector3f& q : points) {
    if (cellOf(q) == GridGeometry::kOutside) continue;
    const Float3 p{q.x(), q.y(), q.z()};
    if (kept_.voxelTaken(p) || kept_.anyWithin(p, min_distance_)) continue;
    kept_.insert(p);
    added.push_back(kept_.points.back());
  }
  return added;
}

std::vector<Float4> ColliderSet::addInSlabs(const std::vector<Eigen::Vector3f>& points) {
  const float width = std::max(kSlabWidth, min_distance_);
  const float x0 = grid_.geom.origin[0];
  const float extent = grid_.geom.cell[0] * float(grid_.geom.dims[0]);
  const std::size_t slabs = std::max<std::size_t>(1, std::size_t(std::ceil(extent / width)));
  // Each slab's points, in the batch's order.
  std::vector<std::vector<std::uint32_t>> members(slabs);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (cellOf(points[i]) == GridGeometry::kOutside) continue;
    const std::size_t s = std::min(slabs - 1, std::size_t(std::max(0.f, (points[i].x() - x0) / width)));
    members[s].push_back(std::uint32_t(i));
  }
  std::vector<Store> kept(slabs, Store(grid_, min_distance_));
  const auto refused = [&](const Float3& p, std::size_t s) {
    const auto near = [&](const Store& store) { return store.anyWithin(p, min_distance_); };
    if (kept[s].voxelTaken(p) || kept_.voxelTaken(p) || near(kept[s]) || near(kept_)) return true;
    // The slabs beside it, where p lies within d of their side.
    const float lo = x0 + float(s) * width;
    return (s > 0 && p.x - lo < min_distance_ && near(kept[s - 1])) ||
           (s + 1 < slabs && lo + width - p.x < min_distance_ && near(kept[s + 1]));
  };
  for (std::size_t parity : {0, 1}) {
    parallel::parallelFor((slabs + 1 - parity) / 2, int(threads_), [&](std::size_t k) {
      const std::size_t s = 2 * k + parity;
      for (std::uint32_t i : members[s]) {
        const Float3 p{points[i].x(), points[i].y(), points[i].z()};
        if (!refused(p, s)) kept[s].insert(p);
      }
    });
  }
  std::vector<Float4> added;
  for (const Store& slab : kept) {
    for (const Float4& c : slab.points) {
      kept_.insert(xyz(c));
      added.push_back(c);
    }
  }
  return added;
}

std::uint64_t ColliderSet::Store::voxelOf(const Float3& p) const {
  // p lies in the grid (add() checked): its voxel indices from the grid's corner are >= 0.
  const float* o = grid.geom.origin;
  const auto index = [&](float v, float lo) { return std::uint64_t(std::max(0.f, std::floor((v - lo) / voxel))); };
  return index(p.x, o[0]) | index(p.y, o[1]) << 21 | index(p.z, o[2]) << 42;
}

void ColliderSet::Store::insert(const Float3& p) {
  taken.insert(voxelOf(p));
  cells[grid.geom.linearIndex(grid.geom.cellOf(p.x, p.y, p.z))].push_back(static_cast<std::uint32_t>(points.size()));
  points.push_back(Float4{p.x, p.y, p.z, 0.f});
}

bool ColliderSet::Store::anyWithin(const Float3& p, float radius) const {
  if (cells.empty()) return false;
  const GridGeometry& g = grid.geom;
  const Cell c = g.cellOf(p.x, p.y, p.z);
  const int reach[3] = {static_cast<int>(std::ceil(radius / g.cell[0])),
                        static_cast<int>(std::ceil(radius / g.cell[1])),
                        static_cast<int>(std::ceil(radius / g.cell[2]))};
  for (int z = c.z - reach[2]; z <= c.z + reach[2]; ++z) {
    for (int y = c.y - reach[1]; y <= c.y + reach[1]; ++y) {
      for (int x = c.x - reach[0]; x <= c.x + reach[0]; ++x) {
        const std::uint32_t idx = g.linearIndex(Cell{x, y, z});
        if (idx == GridGeometry::kOutside) continue;
        const auto it = cells.find(idx);
        if (it == cells.end()) continue;
        for (std::uint32_t j : it->second) {
          const Float3 d = xyz(points[j]) - p;
          if (dot(d, d) < radius * radius) return true;
        }
      }
    }
  }
  return false;
}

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

}  // namespace nbv::detail
