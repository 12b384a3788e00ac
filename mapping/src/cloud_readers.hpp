#pragma once
// Internal: one reader per cloud format (cloud_io.cpp dispatches by extension). Each throws
// std::runtime_error starting with the path, and returns the file's coordinates in double:
// cloud_io.cpp shifts them before anything is stored in float.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mapping/cloud_io.hpp"

namespace mapping::detail {

/// Points still in a reader's buffer: x, y, z fields of a fixed numeric type at fixed offsets
/// in records of `step` bytes (PCL's PCLPointCloud2). cloud_io.cpp shifts them straight into
/// the float cloud on every core: at survey scale (10^8 points) a copy in double is 2.8 GB.
struct PackedXyz {
  /// Points per chunk of the parallel passes (fixed, so the order kept is the file's).
  static constexpr std::size_t kChunk = std::size_t(1) << 20;
  std::shared_ptr<const std::vector<std::uint8_t>> data;
  std::size_t count = 0, step = 0;
  std::size_t offset[3] = {0, 0, 0};
  std::uint8_t type[3] = {0, 0, 0};  ///< pcl::PCLPointField datatype codes, checked
  /// Filled by scan(): the finite points of each chunk and their bounds.
  std::vector<std::size_t> finite;
  Eigen::AlignedBox3d box;

  Eigen::Vector3d point(std::size_t i) const;  ///< may be non-finite
  std::size_t chunks() const { return (count + kChunk - 1) / kChunk; }
  /// Counts each chunk's finite points and bounds them, on every core.
  void scan();
  std::size_t finiteCount() const;
};

/// A cloud as its file holds it: coordinates in double, in the file's units and frame (or,
/// from PCL's readers, still packed).
struct RawCloud {
  std::vector<Eigen::Vector3d> points;  ///< finite
  std::optional<PackedXyz> packed;      ///< instead of points, scanned
  std::size_t dropped_non_finite = 0;
  std::string format;
  CloudCrs crs;
  std::size_t size() const { return packed ? packed->finiteCount() : points.size(); }
  /// The packed points into `points` (for the callers that filter them in double).
  void unpack();
};

/// Appends a point if finite, else counts it.
inline void addPoint(RawCloud& c, double x, double y, double z) {
  if (std::isfinite(x) && std::isfinite(y) && std::isfinite(z)) {
    c.points.emplace_back(x, y, z);
  } else {
    ++c.dropped_non_finite;
  }
}

RawCloud readPcd(const std::string& path);   // pcl_cloud_io.cpp
RawCloud readPly(const std::string& path);   // pcl_cloud_io.cpp
RawCloud readText(const std::string& path);  // text_cloud_io.cpp
RawCloud readLas(const std::string& path);   // las_reader.cpp (.las and .laz)
/// The CRS a LAS file's VLRs (and LAS 1.4 EVLRs) name: the OGC WKT record, else the GeoTIFF
/// GeoKeyDirectory; none: empty. A record that runs past the file, a malformed key directory,
/// a user-defined (32767) GeoTIFF code or an empty WKT throws, naming the record and field.
CloudCrs readLasCrs(const std::string& path, std::string_view file, unsigned minor,
                    std::uint16_t header_size);  // las_crs.cpp
void writePcd(const std::string& path, const std::vector<Eigen::Vector3f>& points);
void writePly(const std::string& path, const std::vector<Eigen::Vector3f>& points);

}  // namespace mapping::detail
