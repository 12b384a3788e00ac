#pragma once
// Internal: one reader per cloud format (cloud_io.cpp dispatches by extension). Each throws
// std::runtime_error starting with the path.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "mapping/cloud_io.hpp"

namespace mapping::detail {

/// Appends a point if finite, else counts it.
inline void addPoint(LoadedCloud& c, double x, double y, double z) {
  const Eigen::Vector3f p{float(x), float(y), float(z)};
  if (p.allFinite()) {
    c.points.push_back(p);
  } else {
    ++c.dropped_non_finite;
  }
}

LoadedCloud readPcd(const std::string& path);   // pcl_cloud_io.cpp
LoadedCloud readPly(const std::string& path);   // pcl_cloud_io.cpp
LoadedCloud readText(const std::string& path);  // text_cloud_io.cpp
LoadedCloud readLas(const std::string& path);   // las_reader.cpp (.las and .laz)
void writePcd(const std::string& path, const std::vector<Eigen::Vector3f>& points);
void writePly(const std::string& path, const std::vector<Eigen::Vector3f>& points);

}  // namespace mapping::detail
