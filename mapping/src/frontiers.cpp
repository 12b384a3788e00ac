#include "mapping/frontiers.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>

#include "parallel/parallel_for.hpp"

namespace mapping {

namespace {

/// The leaf keys of the cells whose centres lie in `box`; false when there are none.
bool cellKeys(const octomap::OcTree& tree, const Eigen::AlignedBox3d& box, octomap::OcTreeKey& lo,
              octomap::OcTreeKey& hi) {
  const double h = tree.getResolution() / 2;
  const Eigen::Vector3d first = box.min().array() + h, last = box.max().array() - h;
  if (!tree.coordToKeyChecked(first.x(), first.y(), first.z(), lo) ||
      !tree.coordToKeyChecked(last.x(), last.y(), last.z(), hi))
    throw std::invalid_argument("findFrontiers: the box leaves the map's key range");
  for (int i = 0; i < 3; ++i)
    if (lo[i] > hi[i]) return false;
  return true;
}

}  // namespace

/// The map's classes over the box's cells with a one-cell rim for the neighbour tests, the
/// frontier flag of every inner cell, and the list of frontier cells in grid order.
class FrontierTracker::Grid {
 public:
  Grid(const octomap::OcTreeKey& lo, const octomap::OcTreeKey& hi, double resolution, const FrontierParams& params)
      : params_(params), resolution_factor_(1.0 / resolution), resolution_(resolution) {
    std::size_t cells = 1;
    for (int i = 0; i < 3; ++i) {
      origin_[i] = int(lo[i]) - 1;
      dim_[i] = int(hi[i]) - int(lo[i]) + 3;
      cells *= std::size_t(dim_[i]);
    }
    if (cells > params.max_grid_cells)
      throw std::invalid_argument("findFrontiers: the box spans " + std::to_string(cells) +
                                  " cells, more than FrontierParams.max_grid_cells (" +
                                  std::to_string(params.max_grid_cells) + ")");
    // Revision 0 of every map is the empty map (a loaded one starts at 1 with no log before).
    class_.assign(cells, Occupancy::Unknown);
    flags_.assign(cells, 0);
    // The 26 neighbours as index offsets (an inner cell's neighbours all lie in the grid, and
    // the rim is never frontier).
    const std::ptrdiff_t sx = 1, sy = dim_[0], sz = std::ptrdiff_t(dim_[0]) * dim_[1];
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (dx || dy || dz) around_.push_back(dx * sx + dy * sy + dz * sz);
  }

  void update(const OccupancyMap& map) {
    std::vector<LeafChange> changes;
    if (map.revision() < revision_ || !map.changesSince(revision_, changes)) {
      rasterise(map.tree());
    } else {
      applyChanges(changes);
    }
    revision_ = map.revision();
  }

  std::vector<FrontierCluster> clusters(const OccupancyMap& map) {
    update(map);
    return cluster(map);
  }

  std::vector<Eigen::Vector3d> spreadCells(const OccupancyMap& map, double spacing_m, const std::vector<Ball>& kept_out) {
    if (!(spacing_m > 0.0))
      throw std::invalid_argument("spreadCells: the spacing must be > 0 m, got " + std::to_string(spacing_m));
    update(map);
    const Cubes cubes(map, *this, spacing_m);
    const std::vector<std::vector<Ball>> balls_in = cubes.ballsReaching(kept_out);
    const auto keptOut = [&](const Candidate& c) {
      const Eigen::Vector3d p = cubes.position(coords(c.cell));
      return std::any_of(balls_in[c.cube].begin(), balls_in[c.cube].end(), [&](const Ball& b) { return b.contains(p); });
    };
    // Per cube, the admitted frontier cell nearest its centre, from `parts` stretches of the
    // list, each on a thread of its own. Of equal distances the first in grid order stays,
    // within a stretch and across them.
    const std::size_t parts = parallel::workerCount(params_.threads, listed_.size(), kCellsPerThread);
    const std::size_t stretch = (listed_.size() + parts - 1) / parts;
    const auto forEachCandidate = [&](std::size_t part, const auto& visit) {
      const std::size_t end = std::min(listed_.size(), (part + 1) * stretch);
      for (std::size_t k = std::min(listed_.size(), part * stretch); k < end; ++k) {
        const std::size_t i = listed_[k];
        visit(cubes.of(i, coords(i)));
      }
    };
    const Candidate none{0, std::numeric_limits<double>::infinity(), kNone};
    const auto nearestAdmitted = [&](const auto& admits) {
      std::vector<std::vector<Candidate>> nearest_in(parts, std::vector<Candidate>(cubes.count(), none));
      parallel::parallelFor(parts, int(parts), [&](std::size_t part) {
        forEachCandidate(part, [&](const Candidate& c) {
          if (c.distance2 < nearest_in[part][c.cube].distance2 && admits(c)) nearest_in[part][c.cube] = c;
        });
      });
      std::vector<Candidate> nearest = std::move(nearest_in[0]);
      for (std::size_t part = 1; part < parts; ++part)
        for (std::size_t cube = 0; cube < nearest.size(); ++cube)
          if (nearest_in[part][cube].distance2 < nearest[cube].distance2) nearest[cube] = nearest_in[part][cube];
      return nearest;
    };
    // Each cube's nearest cell first; where that one is kept out, its nearest outside the
    // balls; only where the cell lies in a cluster too small (rare: specks of noise) are the
    // cube's other cells ranked and tried.
    std::vector<std::size_t> chosen(cubes.count(), kNone);
    std::vector<bool> retry(cubes.count(), false);
    std::vector<std::size_t> queue;
    const auto choose = [&](const std::vector<Candidate>& nearest) {
      bool any_retry = false;
      for (const Candidate& c : nearest) {
        if (c.cell == kNone) continue;
        const bool ok = !keptOut(c) && inCluster(c.cell, queue);
        if (ok) chosen[c.cube] = c.cell;
        retry[c.cube] = !ok;
        any_retry = any_retry || !ok;
      }
      return any_retry;
    };
    bool any_retry = choose(nearestAdmitted([](const Candidate&) { return true; }));
    if (any_retry) {
      std::vector<Candidate> outside = nearestAdmitted([&](const Candidate& c) { return retry[c.cube] && !keptOut(c); });
      std::fill(retry.begin(), retry.end(), false);
      any_retry = choose(outside);
    }
    if (any_retry) {
      std::vector<std::vector<Candidate>> others_in(parts);
      parallel::parallelFor(parts, int(parts), [&](std::size_t part) {
        forEachCandidate(part, [&](const Candidate& c) {
          if (retry[c.cube]) others_in[part].push_back(c);
        });
      });
      std::vector<Candidate> others;
      for (const std::vector<Candidate>& o : others_in) others.insert(others.end(), o.begin(), o.end());
      std::sort(others.begin(), others.end());
      for (const Candidate& c : others) {
        if (retry[c.cube] && !keptOut(c) && inCluster(c.cell, queue)) chosen[c.cube] = c.cell, retry[c.cube] = false;
      }
    }
    std::vector<Eigen::Vector3d> cells;
    for (const std::size_t i : chosen)
      if (i != kNone) cells.push_back(centre(map, i));
    return cells;
  }

  Occupancy occupancy(const Eigen::Vector3d& p) const {
    std::array<int, 3> c;
    return cellOf(p, c) ? class_[index(c[0], c[1], c[2])] : Occupancy::Unknown;
  }

  bool isFrontier(const Eigen::Vector3d& p) const {
    std::array<int, 3> c;
    return cellOf(p, c) && (flags_[index(c[0], c[1], c[2])] & kFrontier);
  }

  std::vector<Eigen::Vector3d> frontierCells(const OccupancyMap& map, const Eigen::AlignedBox3d& within) const {
    std::vector<Eigen::Vector3d> out;
    for (const std::size_t i : listed_) {
      if (!(flags_[i] & kFrontier)) continue;
      const Eigen::Vector3d p = centre(map, i);
      if (within.contains(p)) out.push_back(p);
    }
    return out;
  }

  /// Amanatides and Woo's traversal of the cells from `from`'s to `to`'s.
  bool clearLine(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const {
    const Eigen::Vector3d a = gridCoords(from), b = gridCoords(to), d = b - a;
    std::array<int, 3> cell, last, step;
    Eigen::Vector3d t_max, t_delta;
    for (int k = 0; k < 3; ++k) {
      cell[k] = int(std::floor(a[k]));
      last[k] = int(std::floor(b[k]));
      step[k] = d[k] > 0 ? 1 : -1;
      const double inf = std::numeric_limits<double>::infinity();
      t_delta[k] = d[k] != 0 ? std::abs(1.0 / d[k]) : inf;
      const double boundary = d[k] > 0 ? cell[k] + 1.0 : double(cell[k]);
      t_max[k] = d[k] != 0 ? (boundary - a[k]) / d[k] : inf;
    }
    while (cell != last) {
      int k = 0;
      if (t_max[1] < t_max[k]) k = 1;
      if (t_max[2] < t_max[k]) k = 2;
      if (t_max[k] > 1.0) break;  // rounding: `to`'s cell is reached
      cell[k] += step[k];
      t_max[k] += t_delta[k];
      const bool in = cell[0] >= 0 && cell[1] >= 0 && cell[2] >= 0 && cell[0] < dim_[0] && cell[1] < dim_[1] && cell[2] < dim_[2];
      if (!in || class_[index(cell[0], cell[1], cell[2])] != Occupancy::Free) return false;
    }
    return true;
  }

  Eigen::AlignedBox3d bounds() const {
    const auto edge = [&](int a, int cells) { return (double(origin_[a] + cells) - double(kKeyOffset)) * resolution_; };
    return Eigen::AlignedBox3d(Eigen::Vector3d(edge(0, 1), edge(1, 1), edge(2, 1)),
                               Eigen::Vector3d(edge(0, dim_[0] - 1), edge(1, dim_[1] - 1), edge(2, dim_[2] - 1)));
  }

 private:
  enum Flag : std::uint8_t { kFrontier = 1, kListed = 2, kTaken = 4 };
  /// OctoMap's key of the cell at the origin (tree_max_val of a 16-level tree).
  static constexpr int kKeyOffset = 32768;

  /// Continuous grid coordinates of p: cell (x, y, z) spans [x, x + 1) and so on.
  Eigen::Vector3d gridCoords(const Eigen::Vector3d& p) const {
    Eigen::Vector3d g;
    for (int k = 0; k < 3; ++k) g[k] = p[k] * resolution_factor_ + kKeyOffset - origin_[k];
    return g;
  }
  /// The grid cell of p as OctoMap keys it (floor(p / resolution)); false outside the grid.
  bool cellOf(const Eigen::Vector3d& p, std::array<int, 3>& c) const {
    for (int k = 0; k < 3; ++k) {
      c[k] = int(std::floor(p[k] * resolution_factor_)) + kKeyOffset - origin_[k];
      if (c[k] < 0 || c[k] >= dim_[k]) return false;
    }
    return true;
  }
  static constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  /// Frontier cells a thread of spreadCells takes at least: fewer are not worth a thread.
  static constexpr std::size_t kCellsPerThread = std::size_t(1) << 15;

  std::size_t index(int x, int y, int z) const {
    return (std::size_t(z) * std::size_t(dim_[1]) + std::size_t(y)) * std::size_t(dim_[0]) + std::size_t(x);
  }
  std::array<int, 3> coords(std::size_t i) const {
    const std::size_t nx = std::size_t(dim_[0]), ny = std::size_t(dim_[1]);
    return {int(i % nx), int(i / nx % ny), int(i / (nx * ny))};
  }
  bool inner(int x, int y, int z) const {
    return x > 0 && y > 0 && z > 0 && x + 1 < dim_[0] && y + 1 < dim_[1] && z + 1 < dim_[2];
  }

  /// The whole grid from the tree; every inner cell's flag anew.
  void rasterise(const octomap::OcTree& tree) {
    std::fill(class_.begin(), class_.end(), Occupancy::Unknown);
    std::fill(flags_.begin(), flags_.end(), 0);
    listed_.clear();
    const auto clampKey = [](int k) { return octomap::key_type(std::clamp(k, 0, 0xffff)); };
    const octomap::OcTreeKey lo(clampKey(origin_[0]), clampKey(origin_[1]), clampKey(origin_[2]));
    const octomap::OcTreeKey hi(clampKey(origin_[0] + dim_[0] - 1), clampKey(origin_[1] + dim_[1] - 1),
                                clampKey(origin_[2] + dim_[2] - 1));
    const double res = tree.getResolution();
    for (auto it = tree.begin_leafs_bbx(lo, hi); it != tree.end_leafs_bbx(); ++it) {
      const Occupancy c = tree.isNodeOccupied(*it) ? Occupancy::Occupied : Occupancy::Free;
      // A pruned leaf covers a cube of cells: fill its part of the grid.
      const int n = int(std::lround(it.getSize() / res));
      const double h = it.getSize() / 2 - res / 2;
      const octomap::OcTreeKey first = tree.coordToKey(it.getX() - h, it.getY() - h, it.getZ() - h);
      int a[3], b[3];
      for (int i = 0; i < 3; ++i) {
        a[i] = std::max(0, int(first[i]) - origin_[i]);
        b[i] = std::min(dim_[i], int(first[i]) - origin_[i] + n);
      }
      for (int z = a[2]; z < b[2]; ++z)
        for (int y = a[1]; y < b[1]; ++y)
          std::fill_n(class_.begin() + std::ptrdiff_t(index(a[0], y, z)), std::max(0, b[0] - a[0]), c);
    }
    for (int z = 1; z + 1 < dim_[2]; ++z)
      for (int y = 1; y + 1 < dim_[1]; ++y)
        for (int x = 1; x + 1 < dim_[0]; ++x) reflag(x, y, z);
  }

  /// The changed cells' classes, then the flags of each and of its six face neighbours.
  void applyChanges(const std::vector<LeafChange>& changes) {
    const std::size_t listed_before = listed_.size();
    std::vector<std::array<int, 3>> touched;
    for (const LeafChange& c : changes) {
      const int x = int(c.key[0]) - origin_[0], y = int(c.key[1]) - origin_[1], z = int(c.key[2]) - origin_[2];
      if (x < 0 || y < 0 || z < 0 || x >= dim_[0] || y >= dim_[1] || z >= dim_[2]) continue;
      class_[index(x, y, z)] = c.after;
      touched.push_back({x, y, z});
    }
    static constexpr int kFace[7][3] = {{0, 0, 0}, {-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
    for (const auto& [x, y, z] : touched)
      for (const auto& d : kFace)
        if (inner(x + d[0], y + d[1], z + d[2])) reflag(x + d[0], y + d[1], z + d[2]);
    // Drop the cells that stopped being frontier; the list stays in grid order.
    const auto appended = listed_.begin() + std::ptrdiff_t(listed_before);
    std::sort(appended, listed_.end());
    std::inplace_merge(listed_.begin(), appended, listed_.end());
    listed_.erase(std::remove_if(listed_.begin(), listed_.end(),
                                 [&](std::size_t i) {
                                   if (flags_[i] & kFrontier) return false;
                                   flags_[i] &= std::uint8_t(~kListed);
                                   return true;
                                 }),
                  listed_.end());
  }

  /// A frontier cell is free with an unknown face neighbour.
  void reflag(int x, int y, int z) {
    const std::size_t i = index(x, y, z);
    const auto unknown = [&](int ax, int ay, int az) { return class_[index(ax, ay, az)] == Occupancy::Unknown; };
    const bool open = class_[i] == Occupancy::Free &&
                      (unknown(x - 1, y, z) || unknown(x + 1, y, z) || unknown(x, y - 1, z) ||
                       unknown(x, y + 1, z) || unknown(x, y, z - 1) || unknown(x, y, z + 1));
    if (!open) {
      flags_[i] &= std::uint8_t(~kFrontier);
      return;
    }
    flags_[i] |= kFrontier;
    if (!(flags_[i] & kListed)) {
      flags_[i] |= kListed;
      listed_.push_back(i);
    }
  }

  /// 26-connected components of the frontier cells, grown breadth-first in grid order, largest first.
  std::vector<FrontierCluster> cluster(const OccupancyMap& map) {
    std::vector<FrontierCluster> clusters;
    std::vector<std::size_t> queue;
    for (const std::size_t seed : listed_) {
      if (flags_[seed] & kTaken) continue;
      grow(seed, std::numeric_limits<std::size_t>::max(), queue);
      if (queue.size() < params_.min_cluster_size) continue;
      FrontierCluster c;
      c.cells.reserve(queue.size());
      for (const std::size_t i : queue) {
        const Eigen::Vector3d p = centre(map, i);
        c.cells.push_back(p);
        c.centroid += p;
        c.bounds.extend(p);
      }
      c.centroid /= double(c.cells.size());
      clusters.push_back(std::move(c));
    }
    for (const std::size_t i : listed_) flags_[i] &= std::uint8_t(~kTaken);
    std::stable_sort(clusters.begin(), clusters.end(),
                     [](const FrontierCluster& a, const FrontierCluster& b) { return a.size() > b.size(); });
    return clusters;
  }

  /// A cell as a candidate of its cube: ordered by cube, distance to the cube's centre, grid order.
  struct Candidate {
    std::size_t cube;
    double distance2;  ///< to the cube's centre, m²
    std::size_t cell;
    bool operator<(const Candidate& o) const { return std::tie(cube, distance2, cell) < std::tie(o.cube, o.distance2, o.cell); }
  };

  /// The cubes of spacing_m over the grid, by axis: each grid column's centre, cube and offset
  /// from the cube's centre, so that a cell costs three lookups.
  class Cubes {
   public:
    Cubes(const OccupancyMap& map, const Grid& grid, double spacing) : spacing_(spacing) {
      for (int a = 0; a < 3; ++a) {
        for (int x = 0; x < grid.dim_[a]; ++x) {
          octomap::OcTreeKey key(octomap::key_type(grid.origin_[0]), octomap::key_type(grid.origin_[1]),
                                 octomap::key_type(grid.origin_[2]));
          key[a] = octomap::key_type(grid.origin_[a] + x);
          const double c = map.keyToCoord(key)[a];
          const long cube = long(std::floor(c / spacing));
          coord_[a].push_back(c);
          cube_[a].push_back(cube);
          offset_[a].push_back(c - (double(cube) + 0.5) * spacing);
        }
        count_[a] = std::size_t(cube_[a].back() - cube_[a].front() + 1);
      }
    }
    std::size_t count() const { return count_[0] * count_[1] * count_[2]; }
    Eigen::Vector3d position(const std::array<int, 3>& xyz) const {
      return {coord_[0][xyz[0]], coord_[1][xyz[1]], coord_[2][xyz[2]]};
    }
    Candidate of(std::size_t cell, const std::array<int, 3>& xyz) const {
      std::size_t cube = 0;
      double d2 = 0;
      for (int a = 2; a >= 0; --a) {
        cube = cube * count_[a] + std::size_t(cube_[a][xyz[a]] - cube_[a].front());
        d2 += offset_[a][xyz[a]] * offset_[a][xyz[a]];
      }
      return {cube, d2, cell};
    }

    /// Per cube, the balls that reach into it: a cell is tested against its own cube's only.
    std::vector<std::vector<Ball>> ballsReaching(const std::vector<Ball>& balls) const {
      std::vector<std::vector<Ball>> in(count());
      for (std::size_t cube = 0; cube < count(); ++cube) {
        const std::array<std::size_t, 3> i{cube % count_[0], cube / count_[0] % count_[1], cube / (count_[0] * count_[1])};
        Eigen::AlignedBox3d bounds;
        for (int a = 0; a < 3; ++a) {
          bounds.min()[a] = double(cube_[a].front() + long(i[a])) * spacing_;
          bounds.max()[a] = bounds.min()[a] + spacing_;
        }
        for (const Ball& b : balls)
          if (bounds.squaredExteriorDistance(b.centre) < b.radius * b.radius) in[cube].push_back(b);
      }
      return in;
    }

   private:
    double spacing_;
    std::array<std::vector<double>, 3> coord_;  ///< cell centres, m
    std::array<std::vector<long>, 3> cube_;
    std::array<std::vector<double>, 3> offset_;  ///< from the cube's centre, m
    std::array<std::size_t, 3> count_{};
  };

  /// Grows the cluster of frontier cell `seed` breadth-first into `queue`, up to `limit`
  /// cells, marking them taken.
  void grow(std::size_t seed, std::size_t limit, std::vector<std::size_t>& queue) {
    flags_[seed] |= kTaken;
    queue.assign(1, seed);
    for (std::size_t q = 0; q < queue.size() && queue.size() < limit; ++q) {
      for (const std::ptrdiff_t d : around_) {
        const std::size_t n = std::size_t(std::ptrdiff_t(queue[q]) + d);
        if ((flags_[n] & (kFrontier | kTaken)) == kFrontier) {
          flags_[n] |= kTaken;
          queue.push_back(n);
        }
      }
    }
  }

  /// True if frontier cell i lies in a cluster of at least min_cluster_size cells: its cluster
  /// grown only that far.
  bool inCluster(std::size_t i, std::vector<std::size_t>& queue) {
    grow(i, params_.min_cluster_size, queue);
    for (const std::size_t n : queue) flags_[n] &= std::uint8_t(~kTaken);
    return queue.size() >= params_.min_cluster_size;
  }

  Eigen::Vector3d centre(const OccupancyMap& map, std::size_t i) const {
    const auto [x, y, z] = coords(i);
    return map.keyToCoord(octomap::OcTreeKey(octomap::key_type(x + origin_[0]), octomap::key_type(y + origin_[1]),
                                             octomap::key_type(z + origin_[2])));
  }

  FrontierParams params_;
  double resolution_factor_, resolution_;  ///< 1 / cell edge (as OctoMap keys), cell edge, m
  std::array<int, 3> origin_{}, dim_{};
  std::vector<Occupancy> class_;
  std::vector<std::uint8_t> flags_;
  std::vector<std::size_t> listed_;  ///< frontier cells (and, until the next update, former ones)
  std::vector<std::ptrdiff_t> around_;  ///< the 26 neighbours' index offsets
  std::uint64_t revision_ = 0;  ///< of the map the grid shows
};

FrontierTracker::FrontierTracker(const OccupancyMap& map, const Eigen::AlignedBox3d& box, FrontierParams params) {
  if (box.isEmpty()) throw std::invalid_argument("findFrontiers: the box is empty");
  octomap::OcTreeKey lo, hi;
  if (!cellKeys(map.tree(), box, lo, hi)) throw std::invalid_argument("findFrontiers: the box holds no cell centre");
  grid_ = std::make_unique<Grid>(lo, hi, map.resolution(), params);
}

FrontierTracker::~FrontierTracker() = default;
FrontierTracker::FrontierTracker(FrontierTracker&&) noexcept = default;
FrontierTracker& FrontierTracker::operator=(FrontierTracker&&) noexcept = default;

void FrontierTracker::update(const OccupancyMap& map) { grid_->update(map); }

std::vector<FrontierCluster> FrontierTracker::clusters(const OccupancyMap& map) { return grid_->clusters(map); }

std::vector<Eigen::Vector3d> FrontierTracker::spreadCells(const OccupancyMap& map, double spacing_m,
                                                          const std::vector<Ball>& kept_out) {
  return grid_->spreadCells(map, spacing_m, kept_out);
}

Occupancy FrontierTracker::occupancy(const Eigen::Vector3d& p) const { return grid_->occupancy(p); }

bool FrontierTracker::isFrontier(const Eigen::Vector3d& p) const { return grid_->isFrontier(p); }

std::vector<Eigen::Vector3d> FrontierTracker::frontierCells(const OccupancyMap& map, const Eigen::AlignedBox3d& within) const {
  return grid_->frontierCells(map, within);
}

bool FrontierTracker::clearLine(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const {
  return grid_->clearLine(from, to);
}

Eigen::AlignedBox3d FrontierTracker::bounds() const { return grid_->bounds(); }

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
  octomap::OcTreeKey lo, hi;
  if (clipped.isEmpty() || !cellKeys(tree, clipped, lo, hi)) return {};
  return FrontierTracker(map, clipped, params).clusters(map);
}

}  // namespace mapping
