#include "sim_world/observability.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <stdexcept>
#include <string>

#include "require_positive.hpp"

namespace sim_world {

namespace {

constexpr const char* kOwner = "sim_world::ObservabilityParams";

void validate(const ObservabilityParams& p) {
  requirePositive(p.voxel_size_m, kOwner, "voxel_size_m");
  requirePositive(p.clearance_m, kOwner, "clearance_m");
  requirePositive(p.max_range_m, kOwner, "max_range_m");
  // The flood fill steps a cube at a time and checks only the centres it lands on.
  if (!(p.voxel_size_m < 2.0 * p.clearance_m))
    throw std::invalid_argument(std::string(kOwner) + ": voxel_size_m (" + std::to_string(p.voxel_size_m) +
                                ") must be below twice clearance_m (" + std::to_string(p.clearance_m) + ")");
  if (!(std::abs(p.max_elevation_deg) <= 90.0))
    throw std::invalid_argument(std::string(kOwner) + ": max_elevation_deg must lie in [-90, 90], got " +
                                std::to_string(p.max_elevation_deg));
  if (p.rays_per_sample <= 0)
    throw std::invalid_argument(std::string(kOwner) + ": rays_per_sample must be positive, got " +
                                std::to_string(p.rays_per_sample));
}

/// The box's cubes the vehicle can reach from the start: a flood fill over cubes whose centre
/// has the clearance. Face neighbours are voxel_size apart, less than twice the clearance, so
/// the step between two such centres never crosses a surface and the fill never enters a solid.
class ReachableSpace {
 public:
  ReachableSpace(const World& world, const Eigen::Vector3d& start, const ObservabilityParams& p)
      : origin_(world.box().min()), size_(p.voxel_size_m),
        n_((world.box().sizes() / size_).array().ceil().cast<int>().max(1)),
        reachable_(static_cast<std::size_t>(n_.prod()), 0) {
    const auto roomy = [&](const Eigen::Vector3d& c) { return world.clearance(c, p.clearance_m) >= p.clearance_m; };
    if (!world.box().contains(start) || !roomy(start) || world.insideSolid(start))
      throw std::invalid_argument("sim_world::observableSamples: the start is outside the box, inside a solid "
                                  "or nearer than clearance_m to a surface");
    const Eigen::Vector3i first = cellOf(start);
    std::vector<char> visited(reachable_.size(), 0);
    std::deque<Eigen::Vector3i> queue{first};
    visited[index(first)] = 1;
    while (!queue.empty()) {
      const Eigen::Vector3i c = queue.front();
      queue.pop_front();
      if (c != first && !roomy(centre(c))) continue;
      reachable_[index(c)] = 1;
      for (int axis = 0; axis < 3; ++axis) {
        for (int step : {-1, 1}) {
          Eigen::Vector3i next = c;
          next[axis] += step;
          if (!inside(next) || visited[index(next)]) continue;
          visited[index(next)] = 1;
          queue.push_back(next);
        }
      }
    }
  }

  /// Whether the segment from `from` along unit `dir` over `length` passes through a reachable
  /// cube, looked up every half cube (a ray that only clips a cube's corner may be missed).
  bool entered(const Eigen::Vector3d& from, const Eigen::Vector3d& dir, double length) const {
    for (double t = 0.0; t <= length; t += 0.5 * size_) {
      const Eigen::Vector3i c = cellOf(from + t * dir);
      if (inside(c) && reachable_[index(c)]) return true;
    }
    return false;
  }

 private:
  Eigen::Vector3i cellOf(const Eigen::Vector3d& p) const {
    return ((p - origin_) / size_).array().floor().cast<int>();
  }
  Eigen::Vector3d centre(const Eigen::Vector3i& c) const {
    return origin_ + (c.cast<double>().array() + 0.5).matrix() * size_;
  }
  bool inside(const Eigen::Vector3i& c) const { return (c.array() >= 0).all() && (c.array() < n_.array()).all(); }
  std::size_t index(const Eigen::Vector3i& c) const {
    return (static_cast<std::size_t>(c.z()) * n_.y() + c.y()) * n_.x() + c.x();
  }

  Eigen::Vector3d origin_;
  double size_;
  Eigen::Vector3i n_;
  std::vector<char> reachable_;
};

/// A uniform number in [0, 1) from three integers (splitmix64), so each ray's direction depends
/// only on its sample, its number and the seed.
double uniform(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  std::uint64_t z = a * 0x9E3779B97F4A7C15ull ^ (b + 0xBF58476D1CE4E5B9ull) * 0x94D049BB133111EBull ^ c;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
}

/// A direction uniform over the sphere's zone from elevation `min_z` (as sin) to straight up.
Eigen::Vector3d zoneDirection(double u, double v, double min_z) {
  const double z = min_z + (1.0 - min_z) * u, r = std::sqrt(std::max(0.0, 1.0 - z * z));
  const double phi = 2.0 * M_PI * v;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

}  // namespace

std::vector<std::uint32_t> observableSamples(const World& world, const std::vector<Eigen::Vector3d>& samples,
                                             const Eigen::Vector3d& start, const ObservabilityParams& params) {
  validate(params);
  const ReachableSpace space(world, start, params);
  // The sensor looks at most max_elevation up, so looking back from a sample the rays go at
  // least that far down.
  const double min_z = -std::sin(params.max_elevation_deg * M_PI / 180.0);
  // Few rays at a time: most samples are seen by one of the first, and leave the search.
  constexpr int kRaysPerPass = 8;
  constexpr double kOffset = 1e-3;  // m, off the sample's own face
  std::vector<std::uint32_t> pending(samples.size()), seen;
  for (std::uint32_t i = 0; i < pending.size(); ++i) pending[i] = i;
  for (int first = 0; first < params.rays_per_sample && !pending.empty(); first += kRaysPerPass) {
    const int count = std::min(kRaysPerPass, params.rays_per_sample - first);
    std::vector<RayQuery> rays;
    rays.reserve(pending.size() * count);
    for (std::uint32_t s : pending) {
      for (int k = first; k < first + count; ++k) {
        const Eigen::Vector3d d = zoneDirection(uniform(params.seed, s, 2 * k), uniform(params.seed, s, 2 * k + 1), min_z);
        rays.push_back({samples[s] + kOffset * d, d, params.max_range_m});
      }
    }
    const std::vector<double> hits = world.raycast(rays, params.threads);
    std::vector<std::uint32_t> still;
    for (std::size_t j = 0; j < pending.size(); ++j) {
      bool found = false;
      for (int k = 0; k < count && !found; ++k) {
        const RayQuery& r = rays[j * count + k];
        found = space.entered(r.origin, r.direction, std::min(hits[j * count + k], params.max_range_m));
      }
      (found ? seen : still).push_back(pending[j]);
    }
    pending = std::move(still);
  }
  std::sort(seen.begin(), seen.end());
  return seen;
}

}  // namespace sim_world
