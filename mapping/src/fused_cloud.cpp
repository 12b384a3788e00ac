#include "mapping/fused_cloud.hpp"

#include <spdlog/spdlog.h>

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
  // Each chunk's first point per voxel (with its code), then the chunks merged in order.
  const std::size_t chunks = parallel::workerCount(threads, points.size(), 1 << 20);
  std::vector<std::vector<std::pair<std::uint64_t, Eigen::Vector3f>>> firsts(chunks);
  std::vector<std::exception_ptr> failed(chunks);
  parallel::parallelFor(chunks, int(chunks), [&](std::size_t k) {
    try {
      const std::size_t begin = points.size() * k / chunks, end = points.size() * (k + 1) / chunks;
      detail::FlatCodeSet seen((end - begin) / 8);
      for (std::size_t i = begin; i < end; ++i) {
        if (!points[i].allFinite()) continue;
        const std::uint64_t code = voxelCode(points[i].cast<double>(), voxel);
        if (seen.insert(code)) firsts[k].emplace_back(code, points[i]);
      }
    } catch (...) {
      failed[k] = std::current_exception();
    }
  });
  for (const std::exception_ptr& e : failed)
    if (e) std::rethrow_exception(e);
  std::size_t candidates = 0;
  for (const auto& f : firsts) candidates += f.size();
  detail::FlatCodeSet seen(chunks == 1 ? 0 : candidates);
  std::vector<Eigen::Vector3f> out;
  out.reserve(chunks == 1 ? candidates : candidates / 2);
  for (auto& f : firsts) {
    for (const auto& [code, p] : f)
      if (chunks == 1 || seen.insert(code)) out.push_back(p);
    f = {};
  }
  return out;
}

}  // namespace mapping
