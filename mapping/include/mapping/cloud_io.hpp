#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <string>
#include <vector>

namespace mapping {

/// The coordinate reference system a cloud file names for its coordinates, as the file names
/// it (mapping does not interpret it: flight_plan's georeference hands it to PROJ).
struct CloudCrs {
  /// What PROJ reads: "EPSG:28992", "EPSG:28992+5709" (horizontal + vertical, from GeoTIFF
  /// keys) or OGC WKT (LAS 1.4's WKT VLR). Empty: the file names none.
  std::string definition;
  std::string source;  ///< where it was found: "LAS GeoTIFF keys", "LAS OGC WKT VLR"
  /// Metres per unit of z from GeoTIFF's VerticalUnitsGeoKey when no vertical CRS is named;
  /// 0: not stated.
  double vertical_unit_m = 0.0;

  bool empty() const { return definition.empty(); }
};

/// A point cloud read from a file. Files carry no sensor origins: build a map from it with
/// OccupancyMap::insertOccupiedOnly.
///
/// Coordinates are read in double and moved by `shift` before they are stored in float, so
/// that a survey in projected coordinates (x ≈ 487 km, where a float's step is 3 cm) keeps
/// its millimetres: file coordinates = point + shift. Per axis the shift is 0 where every
/// coordinate lies within ±kUnshiftedRange of the file's origin (such files keep their own
/// frame, a float holds them to 0.5 mm), else the centre of the cloud's bounds on that axis,
/// rounded to a whole unit. A georeferenced file (one that names a CRS, or FileFrame::
/// Georeferenced) moves x and y to the centre whatever their size, rounded to 1/1024 unit:
/// geographic degrees (5.387°, where a float's step is 5 cm) are small numbers too. (The
/// centre rather than a LAS header's offset: writers set the offset to 0 or to a round number
/// kilometres away as often as near the points.)
struct LoadedCloud {
  std::vector<Eigen::Vector3f> points;  ///< file coordinates − shift, finite
  std::size_t dropped_non_finite = 0;   ///< NaN/Inf points left out (logged)
  std::string format;                   ///< "pcd", "ply", "xyz", "csv", "las" or "laz"
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();  ///< file coordinates of points' origin
  Eigen::AlignedBox3d file_box;  ///< the points' bounds in file coordinates (double)
  CloudCrs crs;                  ///< the CRS the file names (LAS headers), if any
};

/// Coordinates within this distance of the file's origin are not shifted (file units).
inline constexpr double kUnshiftedRange = 4096.0;

/// What a cloud file's coordinates are known to be, for LoadedCloud's shift.
enum class FileFrame {
  Auto,           ///< georeferenced if the file names a CRS (a LAS header), else a local frame
  Georeferenced,  ///< in a CRS given apart from the file (`nbv plan --crs`)
};

/// Reads a cloud, by extension: .pcd and .ply (PCL, after checking the header against the
/// body), .xyz / .txt / .csv (whitespace, comma or semicolon separated; an optional header
/// line naming x, y, z columns; '#' comments), .las (LAS 1.2-1.4, point formats 0-10) and
/// .laz (LASzip-compressed LAS: formats 0-3 and 6-8, chunks decoded on every core). Any problem — missing file, unknown extension, lying header,
/// truncated body, no x/y/z fields, unparsable line, no finite point — throws
/// std::runtime_error whose message starts with the path and names the problem.
/// A LAS file's CRS comes from its WKT VLR or GeoTIFF keys; a malformed CRS record throws too.
LoadedCloud loadCloud(const std::string& path, FileFrame frame = FileFrame::Auto);

/// Same, keeping only the points inside `box` (file coordinates); no point inside is an error.
LoadedCloud loadCloud(const std::string& path, const Eigen::AlignedBox3d& box);

/// Writes points to .pcd or .ply (binary, PCL) or .xyz (text), atomically (temp file +
/// rename). std::runtime_error naming the path for another extension, no points, or a
/// failed write.
void saveCloud(const std::string& path, const std::vector<Eigen::Vector3f>& points);

}  // namespace mapping
