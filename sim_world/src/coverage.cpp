#include "sim_world/coverage.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "require_positive.hpp"

namespace sim_world {

namespace {

constexpr const char* kOwner = "sim_world::CoverageParams";

/// Centres of the box's voxels that are free, hold surface, or are solid next to free space
/// (a map sees those as the occupied shell). Each column is classified by one vertical ray:
/// a voxel centre is solid where more solids end than begin above it.
std::vector<Eigen::Vector3d> groundTruthVoxels(const World& world, double size,
                                               const std::vector<Eigen::Vector3d>& samples) {
  const Eigen::AlignedBox3d& box = world.box();
  const Eigen::Vector3i n = (box.sizes() / size).array().ceil().cast<int>().max(1);
  auto index = [&](int i, int j, int k) {
    return (static_cast<std::size_t>(k) * n.y() + j) * n.x() + i;
  };
  auto centre = [&](int i, int j, int k) {
    return Eigen::Vector3d(box.min() + (Eigen::Vector3d(i, j, k).array() + 0.5).matrix() * size);
  };
  std::vector<char> surface(static_cast<std::size_t>(n.prod()), 0), solid(surface.size(), 0);
  for (const auto& p : samples) {
    const Eigen::Vector3i c = ((p - box.min()) / size).array().floor().cast<int>().min(n.array() - 1).max(0);
    surface[index(c.x(), c.y(), c.z())] = 1;
  }
  const double below = box.min().z() - 1.0, reach = box.sizes().z() + 2.0;
  for (int j = 0; j < n.y(); ++j) {
    for (int i = 0; i < n.x(); ++i) {
      const Eigen::Vector3d start(centre(i, j, 0).x(), centre(i, j, 0).y(), below);
      if (!world.hasSolidInteriors()) continue;  // surfaces only: every voxel is free
      const auto crossings = world.crossings(start, Eigen::Vector3d::UnitZ(), reach);
      for (int k = 0; k < n.z(); ++k) {
        const double z = centre(i, j, k).z();
        int depth = 0;  // solids left above z minus solids entered above z
        for (const auto& c : crossings)
          if (below + c.range > z) depth += c.entering ? -1 : 1;
        solid[index(i, j, k)] = depth > 0;
      }
    }
  }
  auto freeAt = [&](int i, int j, int k) {
    return i >= 0 && j >= 0 && k >= 0 && i < n.x() && j < n.y() && k < n.z() && !solid[index(i, j, k)];
  };
  std::vector<Eigen::Vector3d> out;
  for (int k = 0; k < n.z(); ++k) {
    for (int j = 0; j < n.y(); ++j) {
      for (int i = 0; i < n.x(); ++i) {
        const bool knowable = !solid[index(i, j, k)] || surface[index(i, j, k)] || freeAt(i - 1, j, k) ||
                              freeAt(i + 1, j, k) || freeAt(i, j - 1, k) || freeAt(i, j + 1, k) ||
                              freeAt(i, j, k - 1) || freeAt(i, j, k + 1);
        if (knowable) out.push_back(centre(i, j, k));
      }
    }
  }
  return out;
}

}  // namespace

Coverage::Coverage(const World& world, CoverageParams params) : params_(params) {
  requirePositive(params_.samples_per_m2, kOwner, "samples_per_m2");
  requirePositive(params_.tau, kOwner, "tau");
  requirePositive(params_.voxel_size, kOwner, "voxel_size");
  origin_ = world.box().min();
  samples_ = world.surfaceSamples(params_.samples_per_m2, params_.seed);
  covered_.assign(samples_.size(), 0);
  for (std::size_t i = 0; i < samples_.size(); ++i)
    grid_[cellKey(cellOf(samples_[i]))].push_back(static_cast<std::uint32_t>(i));
  voxels_ = groundTruthVoxels(world, params_.voxel_size, samples_);
}

Eigen::Vector3i Coverage::cellOf(const Eigen::Vector3d& p) const {
  return ((p - origin_) / params_.tau).array().floor().cast<int>();
}

std::int64_t Coverage::cellKey(const Eigen::Vector3i& c) {
  // 21 bits per axis, offset so that cells a little outside the box stay distinct.
  auto field = [](int v) { return static_cast<std::int64_t>((v + (1 << 20)) & ((1 << 21) - 1)); };
  return (field(c.x()) << 42) | (field(c.y()) << 21) | field(c.z());
}

void Coverage::observe(const std::vector<Eigen::Vector3d>& points) {
  const double tau2 = params_.tau * params_.tau;
  for (const auto& p : points) {
    if (!p.allFinite()) continue;
    const Eigen::Vector3i c = cellOf(p);
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = grid_.find(cellKey(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == grid_.end()) continue;
          for (std::uint32_t s : it->second) {
            if (covered_[s] || (samples_[s] - p).squaredNorm() > tau2) continue;
            covered_[s] = 1;
            ++covered_count_;
          }
        }
      }
    }
  }
}

void Coverage::observe(const SensorScan& scan) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(scan.returns.size());
  for (const auto& r : scan.returns)
    if (r.hit) points.push_back(r.end);
  observe(points);
}

void Coverage::reset() {
  covered_.assign(samples_.size(), 0);
  covered_count_ = 0;
}

std::vector<std::uint32_t> Coverage::coveredSamples() const {
  std::vector<std::uint32_t> out;
  for (std::uint32_t s = 0; s < covered_.size(); ++s) {
    if (covered_[s]) out.push_back(s);
  }
  return out;
}

void Coverage::markCovered(const std::vector<std::uint32_t>& indices) {
  for (std::uint32_t s : indices) {
    if (s >= covered_.size()) {
      throw std::invalid_argument("coverage sample " + std::to_string(s) + " does not exist (" +
                                  std::to_string(covered_.size()) + " samples)");
    }
    if (!covered_[s]) ++covered_count_;
    covered_[s] = 1;
  }
}

std::size_t Coverage::memoryBytes() const {
  std::size_t grid = grid_.bucket_count() * sizeof(void*);
  for (const auto& [key, members] : grid_) grid += sizeof(key) + sizeof(members) + 2 * sizeof(void*) + members.capacity() * sizeof(std::uint32_t);
  return samples_.capacity() * sizeof(Eigen::Vector3d) + covered_.capacity() + grid +
         voxels_.capacity() * sizeof(Eigen::Vector3d);
}

double Coverage::surface() const {
  return samples_.empty() ? 0.0 : static_cast<double>(covered_count_) / samples_.size();
}

double Coverage::volumetric(const std::function<bool(const Eigen::Vector3d&)>& map_knows) const {
  if (voxels_.empty()) return 0.0;
  std::size_t known = 0;
  for (const auto& v : voxels_) known += map_knows(v) ? 1 : 0;
  return static_cast<double>(known) / voxels_.size();
}

}  // namespace sim_world
