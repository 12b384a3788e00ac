#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <string>
#include <vector>

namespace mapping {

/// A point cloud read from a file. Files carry no sensor origins: build a map from it with
/// OccupancyMap::insertOccupiedOnly.
struct LoadedCloud {
  std::vector<Eigen::Vector3f> points;  ///< m, finite
  std::size_t dropped_non_finite = 0;   ///< NaN/Inf points left out (logged)
  std::string format;                   ///< "pcd", "ply", "xyz", "csv", "las" or "laz"
};

/// Reads a cloud, by extension: .pcd and .ply (PCL, after checking the header against the
/// body), .xyz / .txt / .csv (whitespace, comma or semicolon separated; an optional header
/// line naming x, y, z columns; '#' comments), .las (LAS 1.2-1.4, point formats 0-10) and
/// .laz (LASzip-compressed LAS: formats 0-3 and 6-8, chunks decoded on every core). Any problem — missing file, unknown extension, lying header,
/// truncated body, no x/y/z fields, unparsable line, no finite point — throws
/// std::runtime_error whose message starts with the path and names the problem.
LoadedCloud loadCloud(const std::string& path);

/// Same, keeping only the points inside `box`; no point inside is an error.
LoadedCloud loadCloud(const std::string& path, const Eigen::AlignedBox3d& box);

/// Writes points to .pcd or .ply (binary, PCL) or .xyz (text), atomically (temp file +
/// rename). std::runtime_error naming the path for another extension, no points, or a
/// failed write.
void saveCloud(const std::string& path, const std::vector<Eigen::Vector3f>& points);

}  // namespace mapping
