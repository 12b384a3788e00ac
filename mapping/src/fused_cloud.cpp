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

namespace {

constexpr std::size_t kChunk = std::size_t(1) << 20;

/// colliderCloud's bucket of a voxel: one of `buckets` (a power of two), by its column of
/// 2^7 x 2^7 voxels (12.8 m at 0.1 m), hashed.
std::uint32_t bucketOf(std::uint64_t code, std::uint32_t buckets) {
  const std::uint64_t column = ((code & ((1u << 21) - 1)) >> 7) | (((code >> 21) & ((1u << 21) - 1)) >> 7) << 14;
  return std::uint32_t((column * 0x9E3779B97F4A7C15ULL) >> 40) & (buckets - 1);
}

}  // namespace

std::vector<Eigen::Vector3f> colliderCloud(const std::vector<Eigen::Vector3f>& points, const MapParams& params,
                                           int threads) {
  params.validate();
  if (points.size() >= (std::size_t(1) << 32))
    throw std::invalid_argument("colliderCloud: " + std::to_string(points.size()) + " points, at most 2^32 - 1");
  const double voxel = params.collider_voxel;
  const auto codeOf = [&](std::size_t i) { return voxelCode(points[i].cast<double>(), voxel); };
  // The first point of each voxel in the cloud's order. A voxel lies in one bucket of columns
  // of voxels: each bucket's points, in the cloud's order, on a core of their own against a
  // small set of its voxels (one set over 10^8 points misses the cache at every point), the
  // first per voxel marked; then the marked points gathered in the cloud's order. Every pass
  // runs on every core over fixed chunks: the same points whatever the thread count.
  const std::size_t n = points.size(), chunks = (n + kChunk - 1) / kChunk;
  std::uint32_t buckets = 1;
  while (buckets < 65536 && std::size_t(buckets) * 32768 < n) buckets *= 2;
  const auto eachChunk = [&](auto&& body) {
    std::vector<std::exception_ptr> failed(chunks);
    parallel::parallelFor(chunks, threads, [&](std::size_t k) {
      try {
        for (std::size_t i = k * kChunk, end = std::min(n, i + kChunk); i < end; ++i)
          if (points[i].allFinite()) body(k, i);
      } catch (...) {
        failed[k] = std::current_exception();
      }
    });
    for (const std::exception_ptr& e : failed)
      if (e) std::rethrow_exception(e);
  };
  std::vector<std::uint16_t> bucket(n, 0);
  std::vector<std::uint32_t> count(chunks * buckets, 0);
  eachChunk([&](std::size_t k, std::size_t i) {
    bucket[i] = std::uint16_t(bucketOf(codeOf(i), buckets));
    ++count[k * buckets + bucket[i]];
  });
  // Each bucket's points in the cloud's order: chunk k's after chunk k-1's.
  std::vector<std::size_t> begin(buckets + 1, 0), at(count.size());
  for (std::size_t b = 0; b < buckets; ++b) {
    std::size_t next = begin[b];
    for (std::size_t k = 0; k < chunks; ++k) at[k * buckets + b] = next, next += count[k * buckets + b];
    begin[b + 1] = next;
  }
  std::vector<std::uint32_t> order(begin.back());
  eachChunk([&](std::size_t k, std::size_t i) { order[at[k * buckets + bucket[i]]++] = std::uint32_t(i); });
  bucket = {};
  std::vector<std::uint8_t> first(n, 0);
  parallel::parallelFor(buckets, threads, [&](std::size_t b) {
    detail::FlatCodeSet seen((begin[b + 1] - begin[b]) / 2);
    for (std::size_t j = begin[b]; j < begin[b + 1]; ++j)
      if (seen.insert(codeOf(order[j]))) first[order[j]] = 1;
  });
  order = {};
  std::vector<std::size_t> kept(chunks + 1, 0);
  eachChunk([&](std::size_t k, std::size_t i) { kept[k + 1] += first[i]; });
  for (std::size_t k = 0; k < chunks; ++k) kept[k + 1] += kept[k];
  std::vector<Eigen::Vector3f> out(kept.back());
  eachChunk([&](std::size_t k, std::size_t i) {
    if (first[i]) out[kept[k]++] = points[i];
  });
  return out;
}

}  // namespace mapping
