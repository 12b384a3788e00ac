#include "colliders.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace nbv::detail {

std::vector<Float4> ColliderSet::add(const std::vector<Eigen::Vector3f>& points) {
  std::vector<Float4> added;
  for (const Eigen::Vector3f& q : points) {
    if (!q.allFinite()) continue;
    const std::uint32_t cell = grid_.geom.linearIndex(grid_.geom.cellOf(q.x(), q.y(), q.z()));
    if (cell == GridGeometry::kOutside) continue;
    const Float3 p{q.x(), q.y(), q.z()};
    const std::uint64_t voxel = voxelOf(p);
    if (taken_.count(voxel) > 0 || anyWithin(p, min_distance_)) continue;
    taken_.insert(voxel);
    cells_[cell].push_back(static_cast<std::uint32_t>(points_.size()));
    points_.push_back(Float4{p.x, p.y, p.z, 0.f});
    added.push_back(points_.back());
  }
  return added;
}

std::uint64_t ColliderSet::voxelOf(const Float3& p) const {
  // p lies in the grid (add() checked): its voxel indices from the grid's corner are >= 0.
  const float* o = grid_.geom.origin;
  const auto index = [&](float v, float lo) { return std::uint64_t(std::max(0.f, std::floor((v - lo) / voxel_))); };
  return index(p.x, o[0]) | index(p.y, o[1]) << 21 | index(p.z, o[2]) << 42;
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

}  // namespace nbv::detail
