#pragma once
// Clouds in a survey's coordinate reference system (a projected grid such as RD New, UTM or a
// US State Plane zone, or geographic coordinates) placed in the local ENU frame that `nbv
// plan` plans and exports in, through PROJ.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "flight_plan/geodetic.hpp"

namespace flight_plan {

/// A file's heights in their vertical datum (NAP, NAVD88, EGM96, ...) turned into heights
/// above mean sea level as MAVLink and DJI's EGM96 mode want them, through PROJ.
class VerticalDatum {
 public:
  virtual ~VerticalDatum() = default;
  /// The datum as PROJ names it ("NAP height"), or a sentence saying there is none.
  virtual std::string name() const = 0;
  /// The EGM96 height of a position whose altitude is in this datum. Throws
  /// std::invalid_argument naming the datum when PROJ cannot place it (none named, or its
  /// transformation needs a grid that is not installed: the grid is named).
  virtual double egm96Height(const GeodeticPosition& in_datum) const = 0;
};

/// The undulation of EGM96 above the WGS-84 ellipsoid, m (PROJ with proj-data's EGM96 grid):
/// ellipsoidal height = EGM96 height + egm96Undulation. Throws std::runtime_error when the
/// grid is missing.
double egm96Undulation(double lat, double lon);

/// How a file's coordinates (in its CRS) become local ENU metres: each point goes through
/// PROJ to WGS-84 latitude and longitude (the transformation PROJ suggests for the frame's
/// origin, used for every point), its height is scaled to metres, and GeographicLib's
/// LocalCartesian (LocalFrame) places it in the ENU frame tangent at the origin. Every point
/// is transformed, not the grid's axes: a projected grid's north turns from true north
/// across a survey (grid convergence) and its metres are scaled (scale factor), so a shifted
/// grid is not an ENU frame; transformed point by point, exports read back through PROJ agree
/// to well under a millimetre (docs/benchmarks.md, "Georeferenced clouds"). Heights keep
/// their datum: the frame's up is the origin's ellipsoid normal, and LocalFrame adds local
/// heights to the origin's altitude in the same datum (geodetic.hpp).
class Georeference {
 public:
  /// `crs`: anything PROJ reads ("EPSG:28992", "EPSG:28992+5709", OGC WKT, PROJJSON): a
  /// projected or geographic 2-D CRS, or a compound of one with a vertical CRS.
  /// `file_origin`: the file coordinates (CRS units) of the local frame's origin.
  /// `vertical_unit_m`: metres per unit of z where the CRS has no vertical part (0: the
  /// horizontal CRS's linear unit, or metres for a geographic one). Throws
  /// std::invalid_argument naming the CRS when PROJ does not know it, it is of another kind
  /// (geocentric, vertical only, engineering), or no transformation to WGS-84 covers the origin.
  Georeference(const std::string& crs, const Eigen::Vector3d& file_origin, double vertical_unit_m = 0.0);
  ~Georeference();
  Georeference(Georeference&&) noexcept;
  Georeference& operator=(Georeference&&) noexcept;

  /// The local ENU frame: its origin is the file origin's WGS-84 position, its altitude the
  /// file origin's height (metres, in the file's vertical datum).
  const LocalFrame& frame() const;
  std::string crsName() const;          ///< "Amersfoort / RD New + NAP height"
  std::string transformation() const;   ///< the PROJ operation used to WGS-84
  double accuracyM() const;             ///< its stated accuracy, m; < 0 unknown (an exact conversion)
  std::shared_ptr<const VerticalDatum> verticalDatum() const;
  double verticalUnitM() const;         ///< metres per unit of the file's z

  /// One point: file coordinates → local ENU, m.
  Eigen::Vector3d toLocal(const Eigen::Vector3d& file) const;
  /// Many points in place: `points` hold file coordinates − `shift` (mapping::LoadedCloud)
  /// and become local ENU; transformed on every core.
  void toLocal(std::vector<Eigen::Vector3f>& points, const Eigen::Vector3d& shift) const;
  /// A box in file coordinates → the local axis-aligned box holding its eight corners (a
  /// grid's box is turned by the convergence, so the local box is slightly larger).
  Eigen::AlignedBox3d toLocal(const Eigen::AlignedBox3d& file_box) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace flight_plan
