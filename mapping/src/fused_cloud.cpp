#include "mapping/fused_cloud.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <utility>
#include <sstream>
#include <stdexcept>

#include "key_set.hpp"
#include "parallel/parallel_for.hpp"

namespace mapping {

namespace {

constexpr double kHalfRange = double(1 << 20);  // voxels each side of the origin

/// Voxel code: floor(p / voxel) + 2^20 per axis, 21 bits each (never ~0).
std::uint64_t voxelCode(const Eigen::Vector3d& p, double voxel) {
  std::uint64_t code = 0;
  for (int i = 0; i < 3; ++i) {
    const double v = std::floor(p[i] / voxel) + kHalfRange;
    if (!(v >= 0.0 && v < 2.0 * kHalfRange)) {
      std::ostringstream s;
      s << "point (" << p.x() << ", " << p.y() << ", " << p.z() << ") lies beyond the fused cloud's range (+-"
        << kHalfRange * voxel << " m at a " << voxel << " m voxel)";
      throw std::invalid_argument(s.str());
    }
    code |= std::uint64_t(v) << (21 * i);
  }
  return code;
}

}  // namespace

struct FusedCloud::Grids {
  detail::FlatCodeSet dense, collider;
};

FusedCloud::FusedCloud(const MapParams& params) : params_(params), grids_(std::make_unique<Grids>()) {
  params_.validate();
}
FusedCloud::~FusedCloud() = default;
FusedCloud::FusedCloud(FusedCloud&&) noexcept = default;
FusedCloud& FusedCloud::operator=(FusedCloud&&) noexcept = default;

std::size_t FusedCloud::insert(const std::vector<Eigen::Vector3d>& points) { return insertPoints(points); }
std::size_t FusedCloud::insert(const std::vector<Eigen::Vector3f>& points) { return insertPoints(points); }

template <class P>
std::size_t FusedCloud::insertPoints(const std::vector<P>& points) {
  const std::size_t before = dense_.size();
  std::size_t dropped = 0;
  for (const P& q : points) {
    const Eigen::Vector3d p = q.template cast<double>();
    if (!p.allFinite()) {
      ++dropped;
      continue;
    }
    // Both codes first, so a point out of range changes nothing.
    const std::uint64_t dense_code = voxelCode(p, params_.fused_voxel);
    const std::uint64_t collider_code = voxelCode(p, params_.collider_voxel);
    if (grids_->dense.insert(dense_code)) dense_.push_back(p.cast<float>());
    if (grids_->collider.insert(collider_code)) collider_.push_back(p.cast<float>());
  }
  if (dropped > 0) spdlog::warn("mapping: fused cloud dropped {} non-finite points", dropped);
  dropped_non_finite_ += dropped;
  return dense_.size() - before;
}

std::vector<Eigen::Vector3f> FusedCloud::takeNewColliderPoints() {
  std::vector<Eigen::Vector3f> fresh(collider_.begin() + std::ptrdiff_t(taken_), collider_.end());
  taken_ = collider_.size();
  return fresh;
}

std::vector<Eigen::Vector3f> colliderCloud(const std::vector<Eigen::Vector3f>& points, const MapParams& params,
                                           int threads) {
  params.validate();
  const double voxel = params.collider_voxel;
  const auto codeOf = [&](std::size_t i) { return voxelCode(points[i].cast<double>(), voxel); };
  // The first point of each voxel in the cloud's order: each chunk's first per voxel (its
  // voxels in a set of its own), then those whose voxel no earlier chunk holds, both on
  // every core, gathered in order. The same points whatever the thread count.
  const std::size_t chunks = parallel::workerCount(threads, points.size(), 1 << 20);
  std::vector<detail::FlatCodeSet> seen(chunks, detail::FlatCodeSet(0));
  std::vector<std::vector<std::size_t>> firsts(chunks);
  std::vector<std::exception_ptr> failed(chunks);
  parallel::parallelFor(chunks, int(chunks), [&](std::size_t k) {
    try {
      const std::size_t begin = points.size() * k / chunks, end = points.size() * (k + 1) / chunks;
      seen[k] = detail::FlatCodeSet((end - begin) / 2);
      for (std::size_t i = begin; i < end; ++i)
        if (points[i].allFinite() && seen[k].insert(codeOf(i))) firsts[k].push_back(i);
    } catch (...) {
      failed[k] = std::current_exception();
    }
  });
  for (const std::exception_ptr& e : failed)
    if (e) std::rethrow_exception(e);
  std::vector<std::vector<std::uint8_t>> earlier(chunks);  // 1: an earlier chunk holds the voxel
  for (std::size_t k = 1; k < chunks; ++k) {
    earlier[k].assign(firsts[k].size(), 0);
    parallel::parallelForChunks(firsts[k].size(), threads, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        const std::uint64_t code = codeOf(firsts[k][i]);
        for (std::size_t j = 0; j < k && !earlier[k][i]; ++j) earlier[k][i] = seen[j].contains(code);
      }
    });
  }
  seen.clear();
  std::size_t kept = 0;
  for (std::size_t k = 0; k < chunks; ++k)
    kept += firsts[k].size() - (k == 0 ? 0 : std::size_t(std::count(earlier[k].begin(), earlier[k].end(), 1)));
  std::vector<Eigen::Vector3f> out;
  out.reserve(kept);
  for (std::size_t k = 0; k < chunks; ++k) {
    for (std::size_t i = 0; i < firsts[k].size(); ++i)
      if (k == 0 || !earlier[k][i]) out.push_back(points[firsts[k][i]]);
    firsts[k] = {};
  }
  return out;
}

}  // namespace mapping
