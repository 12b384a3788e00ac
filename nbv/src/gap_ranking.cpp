#include "gap_ranking.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace nbv::detail {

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

std::vector<std::uint8_t> openColumns(const GridGeometry& grid, const std::vector<Float4>& colliders,
                                      const SimulationParams& params) {
  const int nx = grid.dims[0], ny = grid.dims[1];
  const auto index = [&](int x, int y) { return std::size_t(y) * nx + x; };
  // Within `reach` columns (Chebyshev) of a column whose flag is set.
  const auto near = [&](const std::vector<std::uint8_t>& flags, int reach) {
    std::vector<std::uint8_t> out(flags.size(), 0);
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        if (!flags[index(x, y)]) continue;
        for (int yy = std::max(0, y - reach); yy <= std::min(ny - 1, y + reach); ++yy)
          for (int xx = std::max(0, x - reach); xx <= std::min(nx - 1, x + reach); ++xx) out[index(xx, yy)] = 1;
      }
    return out;
  };
  std::vector<std::uint8_t> filled(std::size_t(nx) * ny, 0);
  for (const Float4& c : colliders) {
    const Cell cell = grid.cellOf(c.x, c.y, grid.origin[2]);
    if (cell.x >= 0 && cell.y >= 0 && cell.x < nx && cell.y < ny) filled[index(cell.x, cell.y)] = 1;
  }
  // The flood from the sides keeps a column from every collider's, so that the columns a
  // sparse cloud leaves empty between its colliders do not let it in.
  const std::vector<std::uint8_t> blocked = near(filled, 1);
  std::vector<std::uint8_t> reached(filled.size(), 0);
  std::vector<std::size_t> todo;
  const auto reach = [&](int x, int y) {
    const std::size_t k = index(x, y);
    if (!blocked[k] && !reached[k]) reached[k] = 1, todo.push_back(k);
  };
  for (int x = 0; x < nx; ++x) reach(x, 0), reach(x, ny - 1);
  for (int y = 0; y < ny; ++y) reach(0, y), reach(nx - 1, y);
  while (!todo.empty()) {
    const std::size_t k = todo.back();
    todo.pop_back();
    const int x = int(k % nx), y = int(k / nx);
    if (x > 0) reach(x - 1, y);
    if (x + 1 < nx) reach(x + 1, y);
    if (y > 0) reach(x, y - 1);
    if (y + 1 < ny) reach(x, y + 1);
  }
  // And the cloud's rim: a floor hit counts where the particle last touched a collider, up to
  // r + collider radius inside the cloud's last column.
  const float contact = params.particle_radius + params.collider_radius;
  return near(reached, 2 + int(std::ceil(contact / grid.cell[0])));
}

void dropOpenColumns(std::vector<CellGain>& cells, const GridGeometry& grid, const std::vector<std::uint8_t>& open) {
  const std::uint32_t columns = std::uint32_t(grid.dims[0]) * std::uint32_t(grid.dims[1]);
  cells.erase(std::remove_if(cells.begin(), cells.end(), [&](const CellGain& c) { return open[c.cell % columns] != 0; }),
              cells.end());
}

}  // namespace nbv::detail
