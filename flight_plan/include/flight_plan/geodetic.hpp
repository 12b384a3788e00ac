#pragma once
#include <Eigen/Core>
#include <memory>
#include <string_view>

namespace GeographicLib {
class LocalCartesian;
}

namespace flight_plan {

/// A WGS-84 position: latitude and longitude in degrees, altitude in metres.
/// The altitude's datum is the caller's: LocalFrame only adds local heights to it, so an
/// origin given above mean sea level yields altitudes above mean sea level (the geoid's
/// undulation changes by millimetres over a mapping area, which this ignores).
struct GeodeticPosition {
  double lat = 0.0;  ///< degrees north, [-90, 90]
  double lon = 0.0;  ///< degrees east, [-180, 180]
  double alt = 0.0;  ///< metres
};

/// The geodetic position of the local ENU frame's origin (`--origin lat,lon,alt`).
using GeodeticOrigin = GeodeticPosition;

/// Lowest and highest accepted origin altitude, m: below the Dead Sea shore, above Everest.
inline constexpr double kMinOriginAltitude = -500.0;
inline constexpr double kMaxOriginAltitude = 9000.0;

/// Throws std::invalid_argument naming the offending value when the latitude, longitude or
/// altitude is out of range or not finite.
void validateOrigin(const GeodeticOrigin& origin);

/// Parses "lat,lon,alt" (degrees, degrees, metres) and validates it; throws
/// std::invalid_argument quoting the text when it is malformed or out of range.
GeodeticOrigin parseGeodeticOrigin(std::string_view text);

/// The local east-north-up frame tangent to the WGS-84 ellipsoid at an origin, through
/// GeographicLib's LocalCartesian (exact geodetic ↔ geocentric ↔ ENU, no flat-earth terms).
class LocalFrame {
 public:
  /// Validates the origin (see validateOrigin).
  explicit LocalFrame(const GeodeticOrigin& origin);

  const GeodeticOrigin& origin() const { return origin_; }

  /// ENU metres → WGS-84.
  GeodeticPosition toGeodetic(const Eigen::Vector3d& enu) const;
  /// WGS-84 → ENU metres.
  Eigen::Vector3d toLocal(const GeodeticPosition& geodetic) const;

 private:
  GeodeticOrigin origin_;
  std::shared_ptr<const GeographicLib::LocalCartesian> projection_;  // immutable, shared by copies
};

/// The compass heading (degrees clockwise from north, in [0, 360)) of an ENU yaw (radians
/// counter-clockwise from east): heading = 90° − yaw.
double compassHeadingDeg(double enu_yaw);

}  // namespace flight_plan
