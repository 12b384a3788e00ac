#include "mapping/cloud_io.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "cloud_readers.hpp"
#include "file_formats/atomic_file.hpp"
#include "file_util.hpp"

namespace mapping {

namespace {
/// An empty file, before a reader calls it a lying header (missing files and folders are
/// named by the readers' open).
void requireNonEmpty(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(path, ec) && std::filesystem::file_size(path, ec) == 0 && !ec)
    throw std::runtime_error(path + ": empty cloud file (0 bytes)");
}

/// The shift of one axis (see LoadedCloud): none for a file in a local frame, else the centre.
double axisShift(double lo, double hi, bool georeferenced) {
  if (georeferenced) return std::round(0.5 * (lo + hi) * 1024.0) / 1024.0;
  if (lo >= -kUnshiftedRange && hi <= kUnshiftedRange) return 0.0;
  return std::round(0.5 * (lo + hi));
}

/// The file's points, shifted in double, then stored in float.
LoadedCloud shifted(detail::RawCloud raw, FileFrame frame) {
  const bool georeferenced = frame == FileFrame::Georeferenced || !raw.crs.empty();
  LoadedCloud cloud;
  cloud.format = std::move(raw.format);
  cloud.crs = std::move(raw.crs);
  cloud.dropped_non_finite = raw.dropped_non_finite;
  for (const Eigen::Vector3d& p : raw.points) cloud.file_box.extend(p);
  if (cloud.file_box.isEmpty()) return cloud;
  for (int a = 0; a < 3; ++a)
    cloud.shift[a] = axisShift(cloud.file_box.min()[a], cloud.file_box.max()[a], georeferenced && a < 2);
  cloud.points.reserve(raw.points.size());
  for (const Eigen::Vector3d& p : raw.points) cloud.points.push_back((p - cloud.shift).cast<float>());
  return cloud;
}

std::string describe(const Eigen::Vector3d& v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "(%.3f, %.3f, %.3f)", v.x(), v.y(), v.z());
  return buf;
}

detail::RawCloud readRaw(const std::string& path) {
  requireNonEmpty(path);
  const std::string ext = detail::extensionOf(path);
  detail::RawCloud cloud;
  if (ext == ".pcd") {
    cloud = detail::readPcd(path);
  } else if (ext == ".ply") {
    cloud = detail::readPly(path);
  } else if (ext == ".xyz" || ext == ".txt" || ext == ".csv") {
    cloud = detail::readText(path);
  } else if (ext == ".las" || ext == ".laz") {  // the header tells which
    cloud = detail::readLas(path);
  } else {
    throw std::runtime_error(path + ": unknown cloud format '" + ext +
                             "' (expected .pcd, .ply, .xyz, .txt, .csv, .las or .laz)");
  }
  if (cloud.dropped_non_finite > 0)
    spdlog::warn("mapping: {}: dropped {} non-finite points", path, cloud.dropped_non_finite);
  if (cloud.points.empty()) {
    throw std::runtime_error(path + (cloud.dropped_non_finite > 0 ? ": no finite point (all " +
                                                                        std::to_string(cloud.dropped_non_finite) +
                                                                        " are NaN/Inf)"
                                                                  : ": empty cloud (no points)"));
  }
  return cloud;
}

LoadedCloud logged(const std::string& path, LoadedCloud cloud) {
  spdlog::info("mapping: loaded {} points from {} ({}); a file has no sensor origins", cloud.points.size(),
               path, cloud.format);
  if (cloud.shift != Eigen::Vector3d::Zero())
    spdlog::info("mapping: {}: bounds min {} max {}; stored less {} (the local frame's origin)", path,
                 describe(cloud.file_box.min()), describe(cloud.file_box.max()), describe(cloud.shift));
  return cloud;
}
}  // namespace

LoadedCloud loadCloud(const std::string& path, FileFrame frame) { return logged(path, shifted(readRaw(path), frame)); }

LoadedCloud loadCloud(const std::string& path, const Eigen::AlignedBox3d& box) {
  detail::RawCloud cloud = readRaw(path);
  const std::size_t all = cloud.points.size();
  std::size_t kept = 0;
  for (const Eigen::Vector3d& p : cloud.points)
    if (box.contains(p)) cloud.points[kept++] = p;
  cloud.points.resize(kept);
  if (kept == 0) {
    char buf[256];
    std::snprintf(buf, sizeof buf, ": none of its %zu points lies in the box [%g, %g, %g] - [%g, %g, %g]", all,
                  box.min().x(), box.min().y(), box.min().z(), box.max().x(), box.max().y(), box.max().z());
    throw std::runtime_error(path + buf);
  }
  if (kept < all) spdlog::info("mapping: {}: kept {} of {} points inside the box", path, kept, all);
  return logged(path, shifted(std::move(cloud), FileFrame::Auto));
}

void saveCloud(const std::string& path, const std::vector<Eigen::Vector3f>& points) {
  const std::string ext = detail::extensionOf(path);
  if (ext != ".pcd" && ext != ".ply" && ext != ".xyz")
    throw std::runtime_error(path + ": clouds are saved as .pcd, .ply or .xyz, not '" + ext + "'");
  if (points.empty()) throw std::runtime_error(path + ": no points to save");
  if (ext == ".pcd") {
    detail::writePcd(path, points);
  } else if (ext == ".ply") {
    detail::writePly(path, points);
  } else {
    file_formats::writeFileAtomically(path, [&](std::ostream& out) {
      char line[96];
      for (const Eigen::Vector3f& p : points) {
        // %.9g: a float survives the round trip exactly.
        const int n = std::snprintf(line, sizeof line, "%.9g %.9g %.9g\n", p.x(), p.y(), p.z());
        out.write(line, n);
      }
    });
  }
}

}  // namespace mapping
