#include "mapping/cloud_io.hpp"

#include <spdlog/spdlog.h>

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
}  // namespace

LoadedCloud loadCloud(const std::string& path) {
  requireNonEmpty(path);
  const std::string ext = detail::extensionOf(path);
  LoadedCloud cloud;
  if (ext == ".pcd") {
    cloud = detail::readPcd(path);
  } else if (ext == ".ply") {
    cloud = detail::readPly(path);
  } else if (ext == ".xyz" || ext == ".txt" || ext == ".csv") {
    cloud = detail::readText(path);
  } else if (ext == ".las") {
    cloud = detail::readLas(path);
  } else if (ext == ".laz") {
    throw std::runtime_error(path + ": compressed LAZ is not supported (decompress it to .las)");
  } else {
    throw std::runtime_error(path + ": unknown cloud format '" + ext +
                             "' (expected .pcd, .ply, .xyz, .txt, .csv or .las)");
  }
  if (cloud.dropped_non_finite > 0)
    spdlog::warn("mapping: {}: dropped {} non-finite points", path, cloud.dropped_non_finite);
  if (cloud.points.empty()) {
    throw std::runtime_error(path + (cloud.dropped_non_finite > 0 ? ": no finite point (all " +
                                                                        std::to_string(cloud.dropped_non_finite) +
                                                                        " are NaN/Inf)"
                                                                  : ": empty cloud (no points)"));
  }
  spdlog::info("mapping: loaded {} points from {} ({}); a file has no sensor origins", cloud.points.size(),
               path, cloud.format);
  return cloud;
}

LoadedCloud loadCloud(const std::string& path, const Eigen::AlignedBox3d& box) {
  LoadedCloud cloud = loadCloud(path);
  const std::size_t all = cloud.points.size();
  std::size_t kept = 0;
  for (const Eigen::Vector3f& p : cloud.points)
    if (box.contains(p.cast<double>())) cloud.points[kept++] = p;
  cloud.points.resize(kept);
  if (kept == 0) {
    char buf[256];
    std::snprintf(buf, sizeof buf, ": none of its %zu points lies in the box [%g, %g, %g] - [%g, %g, %g]", all,
                  box.min().x(), box.min().y(), box.min().z(), box.max().x(), box.max().y(), box.max().z());
    throw std::runtime_error(path + buf);
  }
  if (kept < all) spdlog::info("mapping: {}: kept {} of {} points inside the box", path, kept, all);
  return cloud;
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
