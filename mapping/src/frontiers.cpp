#include "mapping/frontiers.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace mapping {

namespace {

/// The map's classes over a box of cells, with a one-cell rim for the neighbour tests.
class ClassGrid {
 public:
  ClassGrid(const octomap::OcTree& tree, const octomap::OcTreeKey& lo, const octomap::OcTreeKey& hi,
            std::size_t max_cells)
      : tree_(tree) {
    std::size_t cells = 1;
    for (int i = 0; i < 3; ++i) {
      origin_[i] = int(lo[i]) - 1;
      dim_[i] = int(hi[i]) - int(lo[i]) + 3;
      cells *= std::size_t(dim_[i]);
    }
    if (cells > max_cells)
      throw std::invalid_argument("findFrontiers: the box spans " + std::to_string(cells) +
                                  " cells, more than FrontierParams.max_grid_cells (" + std::to_string(max_cells) + ")");
    class_.assign(cells, Occupancy::Unknown);
    rasterise();
  }

  int dim(int i) const { return dim_[i]; }
  std::size_t index(int x, int y, int z) const {
    return (std::size_t(z) * std::size_t(dim_[1]) + std::size_t(y)) * std::size_t(dim_[0]) + std::size_t(x);
  }
  Occupancy at(int x, int y, int z) const { return class_[index(x, y, z)]; }
  octomap::OcTreeKey keyOf(int x, int y, int z) const {
    return octomap::OcTreeKey(octomap::key_type(x + origin_[0]), octomap::key_type(y + origin_[1]),
                              octomap::key_type(z + origin_[2]));
  }

 private:
  void rasterise() {
    const auto clampKey = [](int k) { return octomap::key_type(std::clamp(k, 0, 0xffff)); };
    const octomap::OcTreeKey lo(clampKey(origin_[0]), clampKey(origin_[1]), clampKey(origin_[2]));
    const octomap::OcTreeKey hi(clampKey(origin_[0] + dim_[0] - 1), clampKey(origin_[1] + dim_[1] - 1),
                                clampKey(origin_[2] + dim_[2] - 1));
    const double res = tree_.getResolution();
    for (auto it = tree_.begin_leafs_bbx(lo, hi); it != tree_.end_leafs_bbx(); ++it) {
      const Occupancy c = tree_.isNodeOccupied(*it) ? Occupancy::Occupied : Occupancy::Free;
      // A pruned leaf covers a cube of cells: fill its part of the grid.
      const int n = int(std::lround(it.getSize() / res));
      const double h = it.getSize() / 2 - res / 2;
      const octomap::OcTreeKey first = tree_.coordToKey(it.getX() - h, it.getY() - h, it.getZ() - h);
      int a[3], b[3];
      for (int i = 0; i < 3; ++i) {
        a[i] = std::max(0, int(first[i]) - origin_[i]);
        b[i] = std::min(dim_[i], int(first[i]) - origin_[i] + n);
      }
      for (int z = a[2]; z < b[2]; ++z)
        for (int y = a[1]; y < b[1]; ++y)
          std::fill_n(class_.begin() + std::ptrdiff_t(index(a[0], y, z)), std::max(0, b[0] - a[0]), c);
    }
  }

  const octomap::OcTree& tree_;
  std::array<int, 3> origin_{}, dim_{};
  std::vector<Occupancy> class_;
};

}  // namespace

std::vector<FrontierCluster> findFrontiers(const OccupancyMap& map, const Eigen::AlignedBox3d& box,
                                           const FrontierParams& params) {
  const octomap::OcTree& tree = map.tree();
  if (box.isEmpty()) throw std::invalid_argument("findFrontiers: the box is empty");
  if (tree.size() == 0) return {};
  // Clip to the known part of the map: no free cell lies outside it.
  double mn[3], mx[3];
  tree.getMetricMin(mn[0], mn[1], mn[2]);
  tree.getMetricMax(mx[0], mx[1], mx[2]);
  const Eigen::AlignedBox3d clipped =
      box.intersection(Eigen::AlignedBox3d(Eigen::Vector3d(mn[0], mn[1], mn[2]), Eigen::Vector3d(mx[0], mx[1], mx[2])));
  if (clipped.isEmpty()) return {};
  // The cells whose centres lie in the box.
  const double h = tree.getResolution() / 2;
  const Eigen::Vector3d first = clipped.min().array() + h, last = clipped.max().array() - h;
  octomap::OcTreeKey lo, hi;
  if (!tree.coordToKeyChecked(first.x(), first.y(), first.z(), lo) ||
      !tree.coordToKeyChecked(last.x(), last.y(), last.z(), hi))
    throw std::invalid_argument("findFrontiers: the box leaves the map's key range");
  for (int i = 0; i < 3; ++i)
    if (lo[i] > hi[i]) return {};
  const ClassGrid grid(tree, lo, hi, params.max_grid_cells);

  // Frontier cells of the inner grid (the rim only serves as neighbours).
  const int nx = grid.dim(0), ny = grid.dim(1), nz = grid.dim(2);
  std::vector<std::uint8_t> frontier(std::size_t(nx) * ny * nz, 0);
  for (int z = 1; z + 1 < nz; ++z)
    for (int y = 1; y + 1 < ny; ++y)
      for (int x = 1; x + 1 < nx; ++x) {
        if (grid.at(x, y, z) != Occupancy::Free) continue;
        const bool open = grid.at(x - 1, y, z) == Occupancy::Unknown || grid.at(x + 1, y, z) == Occupancy::Unknown ||
                          grid.at(x, y - 1, z) == Occupancy::Unknown || grid.at(x, y + 1, z) == Occupancy::Unknown ||
                          grid.at(x, y, z - 1) == Occupancy::Unknown || grid.at(x, y, z + 1) == Occupancy::Unknown;
        frontier[grid.index(x, y, z)] = open;
      }

  // 26-connected components, grown breadth-first; cells are cleared as they are taken.
  std::vector<FrontierCluster> clusters;
  std::vector<std::array<int, 3>> queue;
  for (int z = 1; z + 1 < nz; ++z)
    for (int y = 1; y + 1 < ny; ++y)
      for (int x = 1; x + 1 < nx; ++x) {
        if (!frontier[grid.index(x, y, z)]) continue;
        frontier[grid.index(x, y, z)] = 0;
        queue.assign(1, {x, y, z});
        for (std::size_t q = 0; q < queue.size(); ++q) {
          const auto [cx, cy, cz] = queue[q];
          for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
              for (int dx = -1; dx <= 1; ++dx) {
                const int ax = cx + dx, ay = cy + dy, az = cz + dz;  // the rim is never frontier
                std::uint8_t& f = frontier[grid.index(ax, ay, az)];
                if (f) {
                  f = 0;
                  queue.push_back({ax, ay, az});
                }
              }
        }
        if (queue.size() < params.min_cluster_size) continue;
        FrontierCluster c;
        c.cells.reserve(queue.size());
        for (const auto& [cx, cy, cz] : queue) {
          const Eigen::Vector3d p = map.keyToCoord(grid.keyOf(cx, cy, cz));
          c.cells.push_back(p);
          c.centroid += p;
          c.bounds.extend(p);
        }
        c.centroid /= double(c.cells.size());
        clusters.push_back(std::move(c));
      }
  std::stable_sort(clusters.begin(), clusters.end(),
                   [](const FrontierCluster& a, const FrontierCluster& b) { return a.size() > b.size(); });
  return clusters;
}

}  // namespace mapping
