#include "mapping/occupancy_map.hpp"

#include <octomap/OcTree.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <exception>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "file_util.hpp"
#include "key_set.hpp"
#include "mapping/cloud_io.hpp"
#include "octree_file.hpp"
#include "parallel/parallel_for.hpp"

namespace mapping {

using detail::FlatCodeSet;
using detail::mortonOf;

/// OcTree with access to the root, so a batch can be applied in one depth-first pass.
class OccupancyMap::Tree : public octomap::OcTree {
 public:
  explicit Tree(double resolution) : octomap::OcTree(resolution) {}
  /// The root, created (and counted) when the tree is empty; `created` tells which.
  octomap::OcTreeNode* rootForUpdate(bool& created) {
    created = root == nullptr;
    if (created) {
      root = new octomap::OcTreeNode();
      ++tree_size;
    }
    return root;
  }
};

namespace {

/// One cell's update of a batch: its Morton code and its log-odds increment.
struct Update {
  std::uint64_t morton;
  float log_odds;
};

constexpr unsigned kTreeDepth = 16;

std::string str(const Eigen::Vector3d& p) {
  std::ostringstream s;
  s << '(' << p.x() << ", " << p.y() << ", " << p.z() << ')';
  return s.str();
}

octomap::point3d toPoint(const Eigen::Vector3d& p) {
  return octomap::point3d(float(p.x()), float(p.y()), float(p.z()));
}

/// Cell-key bounds of MapParams' box (inclusive), clipped to the key range.
struct KeyBox {
  octomap::OcTreeKey lo{0, 0, 0};
  octomap::OcTreeKey hi{0xffff, 0xffff, 0xffff};
  bool unlimited() const {
    for (int i = 0; i < 3; ++i)
      if (lo[i] != 0 || hi[i] != 0xffff) return false;
    return true;
  }
  bool contains(const octomap::OcTreeKey& k) const {
    for (int i = 0; i < 3; ++i)
      if (k[i] < lo[i] || k[i] > hi[i]) return false;
    return true;
  }
};

KeyBox keyBoxOf(const octomap::OcTree& tree, const MapParams& p) {
  KeyBox box;
  const double limit = 32768.0 * tree.getResolution();
  for (int i = 0; i < 3; ++i) {
    if (p.box_min[i] > -limit) box.lo[i] = tree.coordToKey(std::min(p.box_min[i], limit * 0.999999));
    if (p.box_max[i] < limit) box.hi[i] = tree.coordToKey(std::max(p.box_max[i], -limit * 0.999999));
  }
  return box;
}

/// A beam to ray-cast: free from origin to end; the end cell occupied when `hit`.
struct Beam {
  octomap::point3d origin;
  octomap::point3d end;
  octomap::point3d free_end;  ///< where clearing stops (end, or nearer with a free range)
  bool hit;
};

/// Beam from o towards p, cut at `range` as OctoMap's computeUpdate cuts at maxrange
/// (same float arithmetic, so the same cells); it clears free space only up to `free_range`
/// from o (<= 0: all the way).
Beam makeBeam(const octomap::point3d& o, const octomap::point3d& p, double range, double free_range, bool hit) {
  const auto within = [&](const octomap::point3d& q, double limit) {
    return limit > 0.0 && (q - o).norm() > limit ? o + (q - o).normalized() * float(limit) : q;
  };
  const bool cut = range > 0.0 && (p - o).norm() > range;
  const octomap::point3d end = within(p, range);
  return {o, end, within(end, free_range), hit && !cut};
}

/// OctoMap's isNodeOccupied: occupied at or above the threshold.
Occupancy classify(const octomap::OcTreeNode* node, float occupied_from) {
  return node->getLogOdds() >= occupied_from ? Occupancy::Occupied : Occupancy::Free;
}

/// Which worker de-duplicates a cell: cells are split by hash so workers never share one.
inline std::size_t partitionOf(std::uint64_t packed, std::size_t parts) {
  return std::size_t((((packed * 0xD6E8FEB86659FD93ULL) >> 32) * parts) >> 32);
}

/// One ray-casting thread's buffers.
struct Worker {
  octomap::KeyRay ray;
  std::vector<FlatCodeSet> free;                     // by partition: cells this worker cleared
  std::vector<std::vector<std::uint64_t>> occupied;  // by partition: its hit cells
  FlatCodeSet merged_free, merged_occupied;          // its partition, over all workers
  std::vector<Update> updates;                       // its partition's updates
};

}  // namespace

/// Per-scan buffers, kept so that a scan costs no allocation once the sizes have settled.
struct OccupancyMap::Scratch {
  std::vector<Beam> beams;
  std::vector<Worker> workers;
  std::vector<Update> updates, sort_buffer;
  std::vector<LeafChange> changes;

  void resize(std::size_t n) {
    if (workers.size() != n) workers = std::vector<Worker>(n);
    for (Worker& w : workers) {
      w.free.resize(n);
      w.occupied.resize(n);
      for (FlatCodeSet& f : w.free) f.clear();
      for (auto& o : w.occupied) o.clear();
      w.merged_free.clear();
      w.merged_occupied.clear();
      w.updates.clear();
    }
  }
};

namespace {

/// Phase 1 of a scan: ray-cast beams [begin, end), filing each cell under its partition.
void castBeams(const octomap::OcTree& tree, const KeyBox* box, const Beam* begin, const Beam* end,
               Worker& w) {
  const std::size_t parts = w.free.size();
  for (const Beam* b = begin; b != end; ++b) {
    tree.computeRayKeys(b->origin, b->free_end, w.ray);  // in range: checked by the caller
    for (const octomap::OcTreeKey& k : w.ray) {
      if (box && !box->contains(k)) continue;
      const std::uint64_t c = detail::packKey(k);
      w.free[parts == 1 ? 0 : partitionOf(c, parts)].insert(c);
    }
    if (b->hit) {
      const octomap::OcTreeKey k = tree.coordToKey(b->end);
      if (box && !box->contains(k)) continue;
      const std::uint64_t c = detail::packKey(k);
      w.occupied[parts == 1 ? 0 : partitionOf(c, parts)].push_back(c);
    }
  }
}

/// Phase 2: partition p's cells over all workers, each once; occupied wins over free
/// (OctoMap's computeUpdate).
void mergePartition(std::vector<Worker>& workers, std::size_t p, float hit,
                    float miss) {
  Worker& me = workers[p];
  FlatCodeSet* free = &workers[0].free[p];
  if (workers.size() > 1) {
    free = &me.merged_free;
    for (const auto& w : workers) w.free[p].forEach([&](std::uint64_t c) { free->insert(c); });
  }
  for (const auto& w : workers)
    for (std::uint64_t c : w.occupied[p]) me.merged_occupied.insert(c);
  free->forEach([&](std::uint64_t c) {
    if (!me.merged_occupied.contains(c)) me.updates.push_back({detail::mortonOfPacked(c), miss});
  });
  me.merged_occupied.forEach([&](std::uint64_t c) { me.updates.push_back({detail::mortonOfPacked(c), hit}); });
}

using HitScans = OccupancyMap::HitScans;

/// The depth-first pass applying a batch sorted by Morton code: each touched inner node is
/// visited once, then pruned or given its children's maximum, as OctoMap's updateNode does
/// on every call (lazy_eval = false).
class BatchUpdater {
 public:
  /// `hit_scans` counts, per cell not yet pinned, the scans it returned beams in; null: no pins.
  BatchUpdater(octomap::OcTree& tree, std::vector<LeafChange>& changes, HitScans* hit_scans, int pin_after)
      : tree_(tree),
        changes_(changes),
        min_(tree.getClampingThresMinLog()),
        max_(tree.getClampingThresMaxLog()),
        occupied_from_(tree.getOccupancyThresLog()),
        hit_scans_(hit_scans),
        pin_after_(pin_after) {}

  template <class U>
  void run(octomap::OcTreeNode* node, bool just_created, const U* begin, const U* end,
           unsigned depth) {
    if (depth == kTreeDepth) return updateLeaf(node, just_created, begin);
    // An existing childless inner node is a pruned leaf: updates it is saturated against
    // change nothing (OctoMap's early abort), so leave it unexpanded when all are such.
    if (!just_created && !tree_.nodeHasChildren(node) && allSaturated(node, begin, end)) return;
    const unsigned shift = 3 * (kTreeDepth - 1 - depth);
    for (const U* group = begin; group != end;) {
      const unsigned pos = unsigned(group->morton >> shift) & 7u;
      // Sorted codes: this child's updates are contiguous; find their end by bisection.
      const U* group_end = unsigned(end[-1].morton >> shift & 7u) == pos
                               ? end
                               : std::partition_point(group, end, [&](const U& u) {
                                   return (unsigned(u.morton >> shift) & 7u) == pos;
                                 });
      bool created = false;
      if (!tree_.nodeChildExists(node, pos)) {
        if (!tree_.nodeHasChildren(node) && !just_created) {
          tree_.expandNode(node);
        } else {
          tree_.createNodeChild(node, pos);
          created = true;
        }
      }
      run(tree_.getNodeChild(node, pos), created, group, group_end, depth + 1);
      group = group_end;
    }
    if (!tree_.pruneNode(node)) node->updateOccupancyChildren();
  }

  std::size_t valueChanges() const { return value_changes_; }

 private:
  template <class U>
  bool allSaturated(const octomap::OcTreeNode* node, const U* begin, const U* end) const {
    const float v = node->getLogOdds();
    return std::all_of(begin, end, [&](const U& u) {
      return (v >= max_ && (u.log_odds >= 0 || hit_scans_)) || (u.log_odds <= 0 && v <= min_);
    });
  }

  template <class U>
  void updateLeaf(octomap::OcTreeNode* leaf, bool just_created, const U* u) {
    const float before = leaf->getLogOdds();
    if (hit_scans_ && !just_created && before >= max_) return;  // pinned (or saturated by hits)
    const Occupancy class_before = just_created ? Occupancy::Unknown : classify(leaf, occupied_from_);
    // OccupancyOcTreeBase::updateNodeLogOdds: add, then clamp.
    leaf->addValue(u->log_odds);
    if (leaf->getLogOdds() < min_) leaf->setLogOdds(min_);
    if (leaf->getLogOdds() > max_) leaf->setLogOdds(max_);
    if (hit_scans_ && u->log_odds > 0) pinIfHitEnough(leaf, u->morton);
    if (!just_created && leaf->getLogOdds() == before) return;
    ++value_changes_;
    const Occupancy class_after = classify(leaf, occupied_from_);
    if (class_after != class_before)
      changes_.push_back({detail::keyOfMorton(u->morton), class_before, class_after});
  }

  /// Counts only where more than one scan is needed: a single hit pins at once.
  void pinIfHitEnough(octomap::OcTreeNode* leaf, std::uint64_t morton) {
    if (pin_after_ > 1) {
      if (leaf->getLogOdds() < max_ && ++(*hit_scans_)[morton] < pin_after_) return;
      hit_scans_->erase(morton);
    }
    leaf->setLogOdds(max_);
  }

  octomap::OcTree& tree_;
  std::vector<LeafChange>& changes_;
  float min_, max_, occupied_from_;
  HitScans* hit_scans_;
  int pin_after_;
  std::size_t value_changes_ = 0;
};

void checkProbability(double p, const char* field, double lo, double hi) {
  if (!(p > lo && p < hi)) {
    throw std::invalid_argument(std::string("MapParams.") + field + " must be in (" +
                                std::to_string(lo) + ", " + std::to_string(hi) + "), got " +
                                std::to_string(p));
  }
}

}  // namespace

void MapParams::validate() const {
  if (!(resolution > 0.0) || !std::isfinite(resolution))
    throw std::invalid_argument("MapParams.resolution must be > 0 m, got " + std::to_string(resolution));
  if (std::isnan(max_range))
    throw std::invalid_argument("MapParams.max_range must be a number (<= 0: unlimited)");
  if (std::isnan(free_range))
    throw std::invalid_argument("MapParams.free_range must be a number (<= 0: unlimited)");
  if (!(no_return_clear_range >= 0.0) || !std::isfinite(no_return_clear_range))
    throw std::invalid_argument("MapParams.no_return_clear_range must be >= 0 m, got " +
                                std::to_string(no_return_clear_range));
  checkProbability(prob_hit, "prob_hit", 0.5, 1.0);
  checkProbability(prob_miss, "prob_miss", 0.0, 0.5);
  checkProbability(occupancy_threshold, "occupancy_threshold", 0.0, 1.0);
  checkProbability(clamp_min, "clamp_min", 0.0, occupancy_threshold);
  checkProbability(clamp_max, "clamp_max", occupancy_threshold, 1.0);
  for (int i = 0; i < 3; ++i) {
    if (std::isnan(box_min[i]) || std::isnan(box_max[i]) || !(box_min[i] <= box_max[i]))
      throw std::invalid_argument("MapParams.box_min must be <= box_max on every axis, got " +
                                  str(box_min) + " and " + str(box_max));
  }
  if (threads < 0) throw std::invalid_argument("MapParams.threads must be >= 0, got " + std::to_string(threads));
  if (pin_after_hit_scans < 0 || pin_after_hit_scans > 255)
    throw std::invalid_argument("MapParams.pin_after_hit_scans must be in [0, 255], got " +
                                std::to_string(pin_after_hit_scans));
  if (!(fused_voxel > 0.0)) throw std::invalid_argument("MapParams.fused_voxel must be > 0 m, got " + std::to_string(fused_voxel));
  if (!(collider_voxel > 0.0))
    throw std::invalid_argument("MapParams.collider_voxel must be > 0 m, got " + std::to_string(collider_voxel));
}

OccupancyMap::OccupancyMap(const MapParams& params) : params_(params) {
  params_.validate();
  tree_ = std::make_shared<Tree>(params_.resolution);
  scratch_ = std::make_unique<Scratch>();
  tree_->setProbHit(params_.prob_hit);
  tree_->setProbMiss(params_.prob_miss);
  tree_->setClampingThresMin(params_.clamp_min);
  tree_->setClampingThresMax(params_.clamp_max);
  tree_->setOccupancyThres(params_.occupancy_threshold);
}

OccupancyMap::OccupancyMap(double resolution) : OccupancyMap([resolution] {
        MapParams p;
        p.resolution = resolution;
        return p;
      }()) {}

OccupancyMap::~OccupancyMap() = default;
OccupancyMap::OccupancyMap(OccupancyMap&&) noexcept = default;
OccupancyMap& OccupancyMap::operator=(OccupancyMap&&) noexcept = default;

bool OccupancyMap::inKeyRange(const Eigen::Vector3d& p) const {
  octomap::OcTreeKey k;
  return p.allFinite() && tree_->coordToKeyChecked(p.x(), p.y(), p.z(), k);
}

InsertStats OccupancyMap::insertScan(const Scan& scan) {
  if (!scan.hit_origins.empty() && scan.hit_origins.size() != scan.hits.size())
    throw std::invalid_argument("Scan.hit_origins has " + std::to_string(scan.hit_origins.size()) +
                                " entries for " + std::to_string(scan.hits.size()) + " hits");
  if (!scan.miss_origins.empty() && scan.miss_origins.size() != scan.misses.size())
    throw std::invalid_argument("Scan.miss_origins has " + std::to_string(scan.miss_origins.size()) +
                                " entries for " + std::to_string(scan.misses.size()) + " misses");
  InsertStats stats;
  std::vector<Beam>& beams = scratch_->beams;
  beams.clear();
  const auto addBeams = [&](const std::vector<Eigen::Vector3d>& ends,
                            const std::vector<Eigen::Vector3d>& origins, double range, bool hit) {
    for (std::size_t i = 0; i < ends.size(); ++i) {
      const Eigen::Vector3d& o = origins.empty() ? scan.origin : origins[i];
      if (!ends[i].allFinite() || !o.allFinite()) {
        ++stats.dropped_non_finite;
        continue;
      }
      const Beam b = makeBeam(toPoint(o), toPoint(ends[i]), range, params_.free_range, hit);
      octomap::OcTreeKey k;
      if (!tree_->coordToKeyChecked(b.origin, k) || !tree_->coordToKeyChecked(b.end, k)) {
        throw std::invalid_argument("scan beam " + str(o) + " -> " + str(ends[i]) +
                                    " leaves the map's key range (+-" +
                                    std::to_string(32768.0 * resolution()) + " m at " +
                                    std::to_string(resolution()) + " m resolution)");
      }
      beams.push_back(b);
    }
  };
  addBeams(scan.hits, scan.hit_origins, params_.max_range, true);
  if (params_.no_return_clear_range > 0.0)
    addBeams(scan.misses, scan.miss_origins, params_.no_return_clear_range, false);
  if (stats.dropped_non_finite > 0)
    spdlog::warn("mapping: dropped {} non-finite scan points", stats.dropped_non_finite);
  stats.beams = beams.size();
  if (beams.empty()) return stats;

  const std::size_t workers = parallel::workerCount(params_.threads, beams.size(), params_.min_beams_per_thread);
  scratch_->resize(workers);
  const KeyBox box = keyBoxOf(*tree_, params_);
  const KeyBox* clip = box.unlimited() ? nullptr : &box;
  const std::size_t chunk = (beams.size() + workers - 1) / workers;
  parallel::parallelFor(workers, int(workers), [&](std::size_t w) {
    const Beam* b = beams.data() + std::min(beams.size(), w * chunk);
    const Beam* e = beams.data() + std::min(beams.size(), (w + 1) * chunk);
    castBeams(*tree_, clip, b, e, scratch_->workers[w]);
  });
  const float hit = tree_->getProbHitLog(), miss = tree_->getProbMissLog();
  parallel::parallelFor(workers, int(workers), [&](std::size_t p) { mergePartition(scratch_->workers, p, hit, miss); });

  std::vector<Update>& updates = scratch_->updates;
  updates.clear();
  for (const auto& w : scratch_->workers) {
    updates.insert(updates.end(), w.updates.begin(), w.updates.end());
    stats.occupied_cells += w.merged_occupied.size();
  }
  stats.free_cells = updates.size() - stats.occupied_cells;
  return apply(stats);
}

InsertStats OccupancyMap::insertOccupiedOnly(const std::vector<Eigen::Vector3f>& points) {
  return insertOccupied(points);
}

InsertStats OccupancyMap::insertOccupiedOnly(const std::vector<Eigen::Vector3d>& points) {
  return insertOccupied(points);
}

template <class P>
InsertStats OccupancyMap::insertOccupied(const std::vector<P>& points) {
  InsertStats stats;
  const KeyBox box = keyBoxOf(*tree_, params_);
  // Each contiguous chunk's cells on a core of its own, then merged: a recorded cloud at
  // survey scale is 10^8 points in 10^7 cells.
  const std::size_t chunks = parallel::workerCount(0, points.size(), 1 << 20);
  std::vector<FlatCodeSet> found(chunks);
  std::vector<std::size_t> dropped(chunks, 0);
  std::vector<std::exception_ptr> failed(chunks);
  parallel::parallelFor(chunks, int(chunks), [&](std::size_t c) {
    try {
      const std::size_t begin = points.size() * c / chunks, end = points.size() * (c + 1) / chunks;
      for (std::size_t i = begin; i < end; ++i) {
        const Eigen::Vector3d p = points[i].template cast<double>();
        if (!p.allFinite()) {
          ++dropped[c];
          continue;
        }
        octomap::OcTreeKey k;
        if (!tree_->coordToKeyChecked(p.x(), p.y(), p.z(), k)) {
          throw std::invalid_argument("point " + str(p) + " lies beyond the map's key range (+-" +
                                      std::to_string(32768.0 * resolution()) + " m at " +
                                      std::to_string(resolution()) + " m resolution)");
        }
        if (box.contains(k)) found[c].insert(mortonOf(k));
      }
    } catch (...) {
      failed[c] = std::current_exception();
    }
  });
  for (const std::exception_ptr& e : failed)
    if (e) std::rethrow_exception(e);
  for (std::size_t d : dropped) stats.dropped_non_finite += d;
  if (stats.dropped_non_finite > 0)
    spdlog::warn("mapping: dropped {} non-finite points", stats.dropped_non_finite);
  std::vector<Update>& updates = scratch_->updates;
  updates.clear();
  const float hit = tree_->getProbHitLog();
  for (FlatCodeSet& cells : found) {
    cells.forEach([&](std::uint64_t c) { updates.push_back({c, hit}); });
    cells = FlatCodeSet();
  }
  // A cell found by several chunks is there once per chunk: sorted, its copies lie side by side.
  if (chunks > 1) {
    detail::radixSortByMorton(updates, scratch_->sort_buffer);
    updates.erase(std::unique(updates.begin(), updates.end(),
                              [](const Update& a, const Update& b) { return a.morton == b.morton; }),
                  updates.end());
  }
  spdlog::info("mapping: {} points without sensor origins inserted occupied-only ({} cells, no "
               "free space cleared)",
               points.size() - stats.dropped_non_finite, updates.size());
  stats.occupied_cells = updates.size();
  return apply(stats);
}

InsertStats OccupancyMap::apply(InsertStats stats) {
  std::vector<Update>& updates = scratch_->updates;
  if (updates.empty()) return stats;
  detail::radixSortByMorton(updates, scratch_->sort_buffer);
  std::vector<LeafChange>& changes = scratch_->changes;
  changes.clear();
  BatchUpdater updater(*tree_, changes, params_.pin_after_hit_scans > 0 ? &hit_scans_ : nullptr,
                       params_.pin_after_hit_scans);
  bool created = false;
  octomap::OcTreeNode* root = tree_->rootForUpdate(created);
  updater.run(root, created, updates.data(), updates.data() + updates.size(), 0);
  stats.changed_leaves = changes.size();
  if (updater.valueChanges() == 0) return stats;

  ++revision_;
  for (const LeafChange& c : changes) log_.push_back({revision_, c});
  while (log_.size() > params_.change_log_capacity) {
    log_floor_ = log_.front().revision;
    log_.pop_front();
  }
  if (listener_ && !changes.empty()) listener_(revision_, changes);
  return stats;
}

bool OccupancyMap::changesSince(std::uint64_t since, std::vector<LeafChange>& out) const {
  if (since < log_floor_) return false;
  auto first = std::upper_bound(log_.begin(), log_.end(), since,
                                [](std::uint64_t r, const LoggedChange& c) { return r < c.revision; });
  for (auto it = first; it != log_.end(); ++it) out.push_back(it->change);
  return true;
}

Occupancy OccupancyMap::occupancy(const Eigen::Vector3d& p) const {
  if (!p.allFinite()) return Occupancy::Unknown;
  const octomap::OcTreeNode* node = tree_->search(p.x(), p.y(), p.z());
  if (node == nullptr) return Occupancy::Unknown;
  return tree_->isNodeOccupied(node) ? Occupancy::Occupied : Occupancy::Free;
}

double OccupancyMap::resolution() const { return tree_->getResolution(); }
const octomap::OcTree& OccupancyMap::tree() const { return *tree_; }
std::shared_ptr<const octomap::OcTree> OccupancyMap::sharedTree() const { return tree_; }

Eigen::Vector3d OccupancyMap::keyToCoord(const octomap::OcTreeKey& key) const {
  const octomap::point3d c = tree_->keyToCoord(key);
  return {c.x(), c.y(), c.z()};
}

void OccupancyMap::save(const std::string& path) const { detail::saveOcTree(*tree_, path); }

OccupancyMap OccupancyMap::load(const std::string& path, const MapParams& params) {
  const detail::OcTreeFile file = detail::readOcTreeFile(path);
  MapParams p = params;
  p.resolution = file.resolution;
  OccupancyMap map(p);
  std::istringstream body(file.body);
  if (file.binary) {
    map.tree_->readBinaryData(body);
  } else {
    map.tree_->readData(body);
  }
  if (map.tree_->size() != file.nodes) {
    throw std::runtime_error(path + ": read " + std::to_string(map.tree_->size()) +
                             " nodes, the header says " + std::to_string(file.nodes));
  }
  ++map.revision_;
  map.log_floor_ = map.revision_;  // a loaded map has no change log: resynchronise from tree()
  spdlog::info("mapping: loaded {} ({} nodes, {} m resolution)", path, file.nodes, file.resolution);
  return map;
}

OccupancyMap OccupancyMap::fromFile(const std::string& path, const MapParams& params) {
  const std::string ext = detail::extensionOf(path);
  if (ext == ".bt" || ext == ".ot") return load(path, params);
  const LoadedCloud cloud = loadCloud(path);
  OccupancyMap map(params);
  try {
    map.insertOccupiedOnly(cloud.points);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  spdlog::warn("mapping: {} holds no sensor origins: its map is occupied-only (unknown space "
               "was not cleared)",
               path);
  return map;
}

}  // namespace mapping
