#include "flight_plan/geodetic.hpp"

#include <GeographicLib/LocalCartesian.hpp>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "file_formats/number_text.hpp"

namespace flight_plan {

namespace {

using file_formats::formatNumber;

void requireInRange(const char* name, double value, double lo, double hi, const char* unit) {
  if (!std::isfinite(value) || value < lo || value > hi) {
    throw std::invalid_argument("geodetic origin: " + std::string(name) + " " +
                                formatNumber(value) + " " + unit + " is outside [" +
                                formatNumber(lo) + ", " + formatNumber(hi) + "]");
  }
}

double parseOriginField(std::string_view field, std::string_view whole) {
  double value = 0.0;
  if (!file_formats::parseNumber(field, value)) {
    throw std::invalid_argument("geodetic origin \"" + std::string(whole) +
                                "\": expected lat,lon,alt in degrees, degrees, metres; \"" +
                                std::string(field) + "\" is not a number");
  }
  return value;
}

}  // namespace

void validateOrigin(const GeodeticOrigin& origin) {
  requireInRange("latitude", origin.lat, -90.0, 90.0, "deg");
  requireInRange("longitude", origin.lon, -180.0, 180.0, "deg");
  requireInRange("altitude", origin.alt, kMinOriginAltitude, kMaxOriginAltitude, "m");
}

GeodeticOrigin parseGeodeticOrigin(std::string_view text) {
  const std::vector<std::string_view> fields = file_formats::splitFields(text, ',');
  if (fields.size() != 3) {
    throw std::invalid_argument("geodetic origin \"" + std::string(text) +
                                "\": expected three comma-separated values lat,lon,alt");
  }
  const GeodeticOrigin origin{parseOriginField(fields[0], text), parseOriginField(fields[1], text),
                              parseOriginField(fields[2], text)};
  validateOrigin(origin);
  return origin;
}

LocalFrame::LocalFrame(const GeodeticOrigin& origin) : origin_(origin) {
  validateOrigin(origin);
  projection_ = std::make_shared<const GeographicLib::LocalCartesian>(
      origin.lat, origin.lon, origin.alt, GeographicLib::Geocentric::WGS84());
}

GeodeticPosition LocalFrame::toGeodetic(const Eigen::Vector3d& enu) const {
  GeodeticPosition g;
  projection_->Reverse(enu.x(), enu.y(), enu.z(), g.lat, g.lon, g.alt);
  return g;
}

Eigen::Vector3d LocalFrame::toLocal(const GeodeticPosition& geodetic) const {
  Eigen::Vector3d enu;
  projection_->Forward(geodetic.lat, geodetic.lon, geodetic.alt, enu.x(), enu.y(), enu.z());
  return enu;
}

double compassHeadingDeg(double enu_yaw) {
  double heading = std::fmod(90.0 - enu_yaw * 180.0 / M_PI, 360.0);
  if (heading < 0.0) heading += 360.0;
  return heading >= 360.0 ? 0.0 : heading;  // -1e-15 + 360 rounds to 360
}

}  // namespace flight_plan
