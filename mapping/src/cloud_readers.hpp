#pragma once
// Internal: one reader per cloud format (cloud_io.cpp dispatches by extension). Each throws
// std::runtime_error starting with the path, and returns the file's coordinates in double:
// cloud_io.cpp shifts them before anything is stored in float.
#include <Eigen/Core>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "mapping/cloud_io.hpp"

namespace mapping::detail {

/// A cloud as its file holds it: coordinates in double, in the file's units and frame.
struct RawCloud {
  std::vector<Eigen::Vector3d> points;  ///< finite
  std::size_t dropped_non_finite = 0;
  std::string format;
  CloudCrs crs;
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
