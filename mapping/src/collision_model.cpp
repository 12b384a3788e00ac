#include "mapping/collision_model.hpp"

#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <octomap/OcTree.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <atomic>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace mapping {

namespace {

using Vec3 = Eigen::Vector3d;

/// "This subtree has no unknown cell", by node address, for the threads that check poses at
/// once. Readers only load: a reader lock was one counter that every core wrote twice per
/// look-up, and sixteen threads checking view positions spent most of their time passing it
/// round. A writer claims a slot with one compare-exchange. An entry is the node's address
/// (below 2^48, even), the answer in bit 0 and the generation in the top 16 bits, so clear()
/// is one increment; a node whose 16 probed slots are taken is simply not memoised.
class CompletenessMemo {
 public:
  std::optional<bool> find(const octomap::OcTreeNode* node) const {
    const std::uint64_t key = keyOf(node);
    if (key == 0) return std::nullopt;
    for (std::size_t i = 0, s = home(node); i < kProbes; ++i, s = (s + 1) & kMask) {
      const std::uint64_t e = slots_[s].load(std::memory_order_acquire);
      if (!current(e)) return std::nullopt;  // inserts fill a probe's slots in order
      if ((e & ~kAnswer) == key) return (e & kAnswer) != 0;
    }
    return std::nullopt;
  }

  void insert(const octomap::OcTreeNode* node, bool complete) {
    const std::uint64_t key = keyOf(node);
    if (key == 0) return;
    const std::uint64_t entry = key | (complete ? kAnswer : 0);
    for (std::size_t i = 0, s = home(node); i < kProbes; ++i, s = (s + 1) & kMask) {
      std::uint64_t e = slots_[s].load(std::memory_order_acquire);
      while (!current(e)) {
        if (slots_[s].compare_exchange_weak(e, entry, std::memory_order_acq_rel)) return;
      }
      if ((e & ~kAnswer) == key) return;  // another thread was first
    }
  }

  /// Forgets every entry. Not concurrent with find() or insert(): the tree changes only then.
  void clear() {
    if (++generation_ < kGenerations) return;
    for (auto& slot : slots_) slot.store(0, std::memory_order_relaxed);
    generation_ = 1;
  }

 private:
  static constexpr int kSlotsLog2 = 20;  // 8 MiB: more nodes than a mission's tree memoises
  static constexpr std::size_t kMask = (std::size_t(1) << kSlotsLog2) - 1;
  static constexpr int kProbes = 16;
  static constexpr std::uint64_t kAnswer = 1;
  static constexpr std::uint64_t kGenerations = std::uint64_t(1) << 16;

  /// The entry's key without the answer; 0 for an address that does not fit the encoding.
  std::uint64_t keyOf(const octomap::OcTreeNode* node) const {
    const auto addr = reinterpret_cast<std::uintptr_t>(node);
    if ((addr >> 48) != 0 || (addr & kAnswer) != 0) return 0;
    return (generation_ << 48) | addr;
  }
  bool current(std::uint64_t e) const { return (e >> 48) == generation_; }
  static std::size_t home(const octomap::OcTreeNode* node) {
    return std::size_t((reinterpret_cast<std::uintptr_t>(node) >> 4) * 0x9E3779B97F4A7C15ull >> (64 - kSlotsLog2));
  }

  std::vector<std::atomic<std::uint64_t>> slots_ = std::vector<std::atomic<std::uint64_t>>(kMask + 1);
  std::uint64_t generation_ = 1;  // 0 marks a slot never written
};

/// Distance from p to the axis-aligned box [lo, hi] (0 inside).
double distanceToBox(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  return (p.cwiseMax(lo).cwiseMin(hi) - p).norm();
}

/// Exact distance from the segment p(t) = a + t d, t in [t0, t1], to the box [lo, hi], over the
/// axes in `axes` (the others ignored). The squared distance is a quadratic in t between the
/// parameters where p(t) crosses a face plane, so each piece is minimised in closed form.
double segmentBoxDistance(const Vec3& a, const Vec3& d, const Vec3& lo, const Vec3& hi, double t0,
                          double t1, int axes = 3) {
  double cuts[8];
  int n = 0;
  cuts[n++] = t0;
  for (int k = 0; k < axes; ++k) {
    if (d[k] == 0.0) continue;
    for (double plane : {lo[k], hi[k]}) {
      const double t = (plane - a[k]) / d[k];
      if (t > t0 && t < t1) cuts[n++] = t;
    }
  }
  cuts[n++] = t1;
  for (int i = 1; i < n; ++i) {  // insertion sort of at most 8 values
    for (int j = i; j > 0 && cuts[j] < cuts[j - 1]; --j) std::swap(cuts[j], cuts[j - 1]);
  }
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i + 1 < n; ++i) {
    // On this piece each axis is below, inside or above the box throughout: f(t) = Σ (e + t d)².
    const double mid = 0.5 * (cuts[i] + cuts[i + 1]);
    double A = 0.0, B = 0.0;
    Vec3 e = Vec3::Zero(), dk = Vec3::Zero();  // dk = 0 on the axes that are inside
    for (int k = 0; k < axes; ++k) {
      const double x = a[k] + mid * d[k];
      if (x >= lo[k] && x <= hi[k]) continue;
      e[k] = a[k] - (x < lo[k] ? lo[k] : hi[k]), dk[k] = d[k];
      A += d[k] * d[k], B += e[k] * d[k];
    }
    const double t = A > 0.0 ? std::clamp(-B / A, cuts[i], cuts[i + 1]) : cuts[i];
    const double f = (e + t * dk).squaredNorm();
    best = std::min(best, f);
  }
  return std::sqrt(best);
}

/// How a cube lies relative to a swept volume.
enum class Overlap { None, Partial, Inside };

/// The inflated shape swept along the segment a→b (a point when a == b).
struct Sweep {
  VehicleShape::Kind kind;
  Vec3 half;  ///< inflated half extents (sphere/cylinder: x = radius)
  Vec3 a, b;

  Vec3 at(double t) const { return a + t * (b - a); }

  /// Distance from p to the segment.
  double distanceToAxis(const Vec3& p) const {
    const Vec3 d = b - a;
    const double dd = d.squaredNorm();
    const double t = dd > 0.0 ? std::clamp((p - a).dot(d) / dd, 0.0, 1.0) : 0.0;
    return (at(t) - p).norm();
  }

  /// Where the open cube [lo, hi] lies: outside the swept volume (touching is outside),
  /// overlapping it, or wholly inside (then its sub-cubes need no further test).
  Overlap classify(const Vec3& lo, const Vec3& hi) const {
    switch (kind) {
      case VehicleShape::Kind::Sphere: {
        // Bounds from the cube's centre settle most cubes without the exact distance.
        const double r = half.x(), hd = 0.5 * (hi - lo).norm();
        const double dc = distanceToAxis(0.5 * (lo + hi));
        if (dc < r) return dc + hd < r ? Overlap::Inside : Overlap::Partial;
        if (dc - hd >= r) return Overlap::None;
        return segmentBoxDistance(a, b - a, lo, hi, 0.0, 1.0) < r ? Overlap::Partial : Overlap::None;
      }
      case VehicleShape::Kind::Box: {
        if (a == b && (lo.array() >= (a - half).array()).all() && (hi.array() <= (a + half).array()).all()) {
          return Overlap::Inside;
        }
        // Box ⊕ cube is the cube grown by the half extents; the segment must enter its inside.
        const Vec3 glo = lo - half, ghi = hi + half;
        double t0 = 0.0, t1 = 1.0;
        for (int k = 0; k < 3; ++k) {
          const double d = b[k] - a[k];
          if (std::abs(d) < 1e-15) {
            if (a[k] <= glo[k] || a[k] >= ghi[k]) return Overlap::None;
            continue;
          }
          double u0 = (glo[k] - a[k]) / d, u1 = (ghi[k] - a[k]) / d;
          if (u0 > u1) std::swap(u0, u1);
          t0 = std::max(t0, u0), t1 = std::min(t1, u1);
        }
        return t0 < t1 ? Overlap::Partial : Overlap::None;
      }
      case VehicleShape::Kind::Cylinder: {
        // Vertical overlap restricts t to an interval; there the horizontal distance decides.
        const double zlo = lo.z() - half.z(), zhi = hi.z() + half.z();
        double t0 = 0.0, t1 = 1.0;
        const double dz = b.z() - a.z();
        if (std::abs(dz) < 1e-15) {
          if (a.z() <= zlo || a.z() >= zhi) return Overlap::None;
        } else {
          double u0 = (zlo - a.z()) / dz, u1 = (zhi - a.z()) / dz;
          if (u0 > u1) std::swap(u0, u1);
          t0 = std::max(t0, u0), t1 = std::min(t1, u1);
          if (t0 >= t1) return Overlap::None;
        }
        if (a == b) {
          const Eigen::Vector2d far =
              (a.head<2>() - lo.head<2>()).cwiseAbs().cwiseMax((a.head<2>() - hi.head<2>()).cwiseAbs());
          if (lo.z() >= a.z() - half.z() && hi.z() <= a.z() + half.z() && far.norm() <= half.x()) {
            return Overlap::Inside;
          }
        }
        // Horizontal distance only (axes x, y) over the vertically overlapping stretch.
        return segmentBoxDistance(a, b - a, lo, hi, t0, t1, 2) < half.x() ? Overlap::Partial
                                                                            : Overlap::None;
      }
    }
    return Overlap::Partial;
  }
};

}  // namespace

void VehicleShape::validate() const {
  const bool is_box = kind == Kind::Box;
  const char* names[3] = {is_box ? "size.x (half extent)" : "size.x (radius)",
                          is_box ? "size.y (half extent)" : "size.y",
                          is_box ? "size.z (half extent)" : "size.z (half height)"};
  for (int k = 0; k < 3; ++k) {
    const bool used = kind == Kind::Box || k == 0 || (kind == Kind::Cylinder && k == 2);
    if (used && !(size[k] > 0.0 && std::isfinite(size[k]))) {
      throw std::invalid_argument(std::string("vehicle shape ") + names[k] + " must be > 0 m, got " +
                                  std::to_string(size[k]));
    }
  }
  if (!(safety_margin >= 0.0 && std::isfinite(safety_margin))) {
    throw std::invalid_argument("vehicle safety_margin must be >= 0 m, got " +
                                std::to_string(safety_margin));
  }
}

Eigen::Vector3d VehicleShape::inflatedHalfExtents() const {
  switch (kind) {
    case Kind::Sphere: return Vec3::Constant(size.x() + safety_margin);
    case Kind::Box: return size.array() + safety_margin;
    case Kind::Cylinder:
      return {size.x() + safety_margin, size.x() + safety_margin, size.z() + safety_margin};
  }
  return Vec3::Zero();
}

double VehicleShape::boundingRadius() const {
  switch (kind) {
    case Kind::Sphere: return size.x();
    case Kind::Box: return size.norm();
    case Kind::Cylinder: return std::hypot(size.x(), size.z());
  }
  return 0.0;
}

struct CollisionModel::Impl {
  const OccupancyMap* map;
  VehicleShape shape;
  UnknownPolicy unknown;
  const octomap::OcTree* tree = nullptr;
  std::shared_ptr<fcl::OcTree<double>> fcl_tree;
  std::shared_ptr<fcl::CollisionGeometry<double>> fcl_shape;  ///< inflated, for sampled poses
  Vec3 half;                                                   ///< inflated half extents
  Vec3 bubble_centre = Vec3::Zero();
  double bubble_radius = 0.0;
  /// Memo of "this subtree has no unknown cell", for nodes of 4 cells and more: most of a
  /// well-scanned map is complete, and one look-up then replaces a walk over its leaves.
  /// Node addresses change when the tree does, so sync() clears it.
  mutable CompletenessMemo complete_cache;
  unsigned cache_depth = 14;

  void rebuild() {
    tree = &map->tree();
    cache_depth = tree->getTreeDepth() - 2;
    clearCache();
    // Alias the map's tree: FCL reads it in place, so map updates are seen without a copy.
    fcl_tree = std::make_shared<fcl::OcTree<double>>(
        std::shared_ptr<const octomap::OcTree>(tree, [](const octomap::OcTree*) {}));
  }

  bool collidesOccupied(const std::shared_ptr<fcl::CollisionGeometry<double>>& geom,
                        const fcl::Transform3d& pose) const {
    const fcl::CollisionObject<double> tree_obj(fcl_tree);
    const fcl::CollisionObject<double> vehicle(geom, pose);
    fcl::CollisionRequest<double> request;  // one contact, no contact details: a yes/no query
    fcl::CollisionResult<double> result;
    return fcl::collide(&tree_obj, &vehicle, request, result) > 0;
  }

  bool collidesOccupiedAt(const Vec3& p) const {
    fcl::Transform3d pose = fcl::Transform3d::Identity();
    pose.translation() = p;
    return collidesOccupied(fcl_shape, pose);
  }

  /// One FCL collide of the capsule a sphere sweeps along a→b.
  bool capsuleCollides(const Vec3& a, const Vec3& b) const {
    const Vec3 d = b - a;
    const double len = d.norm();
    if (len < 1e-9) return collidesOccupiedAt(a);
    auto capsule = std::make_shared<fcl::Capsule<double>>(half.x(), len);
    fcl::Transform3d pose = fcl::Transform3d::Identity();
    pose.linear() = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), d / len).toRotationMatrix();
    pose.translation() = 0.5 * (a + b);
    return collidesOccupied(capsule, pose);
  }

  /// Does the sweep overlap unknown space (a missing OcTree node) outside the free bubble?
  void clearCache() { complete_cache.clear(); }

  /// True if no cell under `node` (at `depth`) is unknown.
  bool complete(const octomap::OcTreeNode* node, unsigned depth) const {
    if (!tree->nodeHasChildren(node)) return true;
    if (depth <= cache_depth) {
      if (const std::optional<bool> known = complete_cache.find(node)) return *known;
    }
    bool all = true;
    for (unsigned i = 0; i < 8 && all; ++i) {
      all = tree->nodeChildExists(node, i) && complete(tree->getNodeChild(node, i), depth + 1);
    }
    if (depth <= cache_depth) complete_cache.insert(node, all);
    return all;
  }

  bool touchesUnknown(const Sweep& sweep) const {
    const Vec3 qlo = sweep.a.cwiseMin(sweep.b) - half, qhi = sweep.a.cwiseMax(sweep.b) + half;
    const double root_half = 0.5 * tree->getNodeSize(0);
    return walkUnknown(tree->getRoot(), 0, Vec3::Zero(), root_half, sweep, qlo, qhi);
  }

  /// `inside`: the cube is known to lie wholly inside the sweep (no geometry test needed).
  bool walkUnknown(const octomap::OcTreeNode* node, unsigned depth, const Vec3& centre, double h,
                   const Sweep& sweep, const Vec3& qlo, const Vec3& qhi, bool inside = false) const {
    const Vec3 lo = centre.array() - h, hi = centre.array() + h;
    if (!inside) {
      if ((lo.array() >= qhi.array()).any() || (hi.array() <= qlo.array()).any()) return false;
      const Overlap o = sweep.classify(lo, hi);
      if (o == Overlap::None) return false;
      inside = o == Overlap::Inside;
    }
    if (node != nullptr && depth <= cache_depth && complete(node, depth)) return false;
    if (node == nullptr) {
      // Unknown. Near the free bubble, split it down to map cells: only the cells the bubble
      // does not wholly contain count.
      if (bubble_radius <= 0.0 || distanceToBox(bubble_centre, lo, hi) >= bubble_radius) return true;
      if (insideBubble(lo.cwiseMax(qlo), hi.cwiseMin(qhi))) return false;
      if (2.0 * h <= 1.0001 * tree->getResolution()) return true;
    } else if (!tree->nodeHasChildren(node)) {
      return false;  // a known leaf (free or occupied)
    }
    const double ch = 0.5 * h;
    for (unsigned i = 0; i < 8; ++i) {
      const Vec3 c = centre + Vec3((i & 1) ? ch : -ch, (i & 2) ? ch : -ch, (i & 4) ? ch : -ch);
      const octomap::OcTreeNode* child =
          node != nullptr && tree->nodeChildExists(node, i) ? tree->getNodeChild(node, i) : nullptr;
      if (walkUnknown(child, depth + 1, c, ch, sweep, qlo, qhi, inside)) return true;
    }
    return false;
  }

  /// True if the box [lo, hi] lies inside the free bubble (a ball is convex: corners suffice).
  bool insideBubble(const Vec3& lo, const Vec3& hi) const {
    for (unsigned i = 0; i < 8; ++i) {
      const Vec3 c((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
      if ((c - bubble_centre).squaredNorm() > bubble_radius * bubble_radius) return false;
    }
    return true;
  }
};

CollisionModel::CollisionModel(const OccupancyMap& map, VehicleShape shape, UnknownPolicy unknown)
    : impl_(std::make_unique<Impl>()) {
  shape.validate();
  impl_->map = &map;
  impl_->shape = shape;
  impl_->unknown = unknown;
  impl_->half = shape.inflatedHalfExtents();
  const Vec3& h = impl_->half;
  switch (shape.kind) {
    case VehicleShape::Kind::Sphere:
      impl_->fcl_shape = std::make_shared<fcl::Sphere<double>>(h.x());
      break;
    case VehicleShape::Kind::Box:
      impl_->fcl_shape = std::make_shared<fcl::Box<double>>(2.0 * h);
      break;
    case VehicleShape::Kind::Cylinder:
      impl_->fcl_shape = std::make_shared<fcl::Cylinder<double>>(h.x(), 2.0 * h.z());
      break;
  }
  impl_->rebuild();
}

CollisionModel::~CollisionModel() = default;
CollisionModel::CollisionModel(CollisionModel&&) noexcept = default;
CollisionModel& CollisionModel::operator=(CollisionModel&&) noexcept = default;

void CollisionModel::sync() {
  if (&impl_->map->tree() != impl_->tree) {
    impl_->rebuild();
  } else {
    // Same tree, maybe new thresholds: FCL copies the occupancy threshold at construction.
    impl_->fcl_tree->setOccupancyThres(impl_->tree->getOccupancyThres());
    impl_->clearCache();
  }
}

bool CollisionModel::isFree(const Eigen::Vector3d& p) const {
  if (!p.allFinite()) return false;
  if (impl_->unknown == UnknownPolicy::Pessimistic &&
      impl_->touchesUnknown(Sweep{impl_->shape.kind, impl_->half, p, p})) {
    return false;
  }
  return !impl_->collidesOccupiedAt(p);
}

bool CollisionModel::isSegmentFree(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                   double step) const {
  if (!(step > 0.0)) {
    throw std::invalid_argument("segment check step must be > 0 m, got " + std::to_string(step));
  }
  if (!a.allFinite() || !b.allFinite()) return false;
  if (impl_->shape.kind == VehicleShape::Kind::Sphere) {
    if (impl_->capsuleCollides(a, b)) return false;
  } else {
    const int n = std::max(1, int(std::ceil((b - a).norm() / step)));
    for (int i = 0; i <= n; ++i) {
      if (impl_->collidesOccupiedAt(a + (b - a) * (double(i) / n))) return false;
    }
  }
  return impl_->unknown == UnknownPolicy::Optimistic ||
         !impl_->touchesUnknown(Sweep{impl_->shape.kind, impl_->half, a, b});
}

void CollisionModel::setFreeBubble(const Eigen::Vector3d& centre, double radius) {
  impl_->bubble_centre = centre;
  impl_->bubble_radius = std::max(0.0, radius);
}

CollisionModel CollisionModel::withShape(const VehicleShape& shape) const {
  CollisionModel other(*impl_->map, shape, impl_->unknown);
  other.setFreeBubble(impl_->bubble_centre, impl_->bubble_radius);
  return other;
}

const VehicleShape& CollisionModel::shape() const { return impl_->shape; }
UnknownPolicy CollisionModel::unknownPolicy() const { return impl_->unknown; }
const OccupancyMap& CollisionModel::map() const { return *impl_->map; }
double CollisionModel::resolution() const { return impl_->tree->getResolution(); }

}  // namespace mapping
