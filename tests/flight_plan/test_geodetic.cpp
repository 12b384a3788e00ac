#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "flight_plan/geodetic.hpp"

namespace {

const flight_plan::GeodeticOrigin kZurich{47.397742, 8.545594, 488.0};

std::string errorOf(const flight_plan::GeodeticOrigin& origin) {
  try {
    flight_plan::validateOrigin(origin);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(LocalFrame, EnuToWgs84AndBackWithinOneCentimetreOverOneKilometre) {
  for (const flight_plan::GeodeticOrigin& origin :
       {kZurich, flight_plan::GeodeticOrigin{-33.8568, 151.2153, 5.0},
        flight_plan::GeodeticOrigin{78.2232, 15.6469, 30.0}}) {
    const flight_plan::LocalFrame frame(origin);
    double worst = 0.0;
    for (double x = -500.0; x <= 500.0; x += 100.0) {
      for (double y = -500.0; y <= 500.0; y += 100.0) {
        for (double z : {0.0, 40.0, 120.0}) {
          const Eigen::Vector3d enu(x, y, z);
          worst = std::max(worst, (frame.toLocal(frame.toGeodetic(enu)) - enu).norm());
        }
      }
    }
    EXPECT_LT(worst, 0.01) << "origin lat " << origin.lat;
  }
}

TEST(LocalFrame, OriginMapsToItself) {
  const flight_plan::LocalFrame frame(kZurich);
  const flight_plan::GeodeticPosition g = frame.toGeodetic(Eigen::Vector3d::Zero());
  EXPECT_NEAR(g.lat, kZurich.lat, 1e-12);
  EXPECT_NEAR(g.lon, kZurich.lon, 1e-12);
  EXPECT_NEAR(g.alt, kZurich.alt, 1e-6);
}

// Independent of GeographicLib: WGS-84 radii of curvature at the equator.
TEST(LocalFrame, MatchesTheEllipsoidsRadiiOfCurvatureAtTheEquator) {
  const flight_plan::LocalFrame frame({0.0, 0.0, 0.0});
  const double a = 6378137.0;                         // equatorial radius, m
  const double f = 1.0 / 298.257223563;               // flattening
  const double meridian = a * (1.0 - f) * (1.0 - f);  // M = a(1-e^2) at the equator
  const double deg = 180.0 / M_PI;

  const flight_plan::GeodeticPosition north = frame.toGeodetic({0.0, 1000.0, 0.0});
  EXPECT_NEAR(north.lat, 1000.0 / meridian * deg, 1e-9);
  EXPECT_NEAR(north.lon, 0.0, 1e-12);

  const flight_plan::GeodeticPosition east = frame.toGeodetic({1000.0, 0.0, 0.0});
  EXPECT_NEAR(east.lon, std::atan(1000.0 / a) * deg, 1e-9);
  // The tangent plane rises above the curving ellipsoid by d^2 / (2R): no flat-earth formula.
  EXPECT_NEAR(east.alt, 1000.0 * 1000.0 / (2.0 * a), 1e-3);
}

TEST(GeodeticOrigin, OutOfRangeValuesAreRejectedByName) {
  EXPECT_NE(errorOf({91.0, 8.0, 400.0}).find("latitude 91"), std::string::npos);
  EXPECT_NE(errorOf({-90.5, 8.0, 400.0}).find("latitude -90.5"), std::string::npos);
  EXPECT_NE(errorOf({47.0, 180.5, 400.0}).find("longitude 180.5"), std::string::npos);
  EXPECT_NE(errorOf({47.0, 8.0, 20000.0}).find("altitude 20000"), std::string::npos);
  EXPECT_NE(errorOf({std::numeric_limits<double>::quiet_NaN(), 8.0, 0.0}).find("latitude"),
            std::string::npos);
  EXPECT_EQ(errorOf({90.0, -180.0, -400.0}), "");
  EXPECT_THROW(flight_plan::LocalFrame({0.0, 200.0, 0.0}), std::invalid_argument);
}

TEST(GeodeticOrigin, ParsesLatLonAlt) {
  const flight_plan::GeodeticOrigin o = flight_plan::parseGeodeticOrigin("47.397742,8.545594,488");
  EXPECT_DOUBLE_EQ(o.lat, 47.397742);
  EXPECT_DOUBLE_EQ(o.lon, 8.545594);
  EXPECT_DOUBLE_EQ(o.alt, 488.0);
}

TEST(GeodeticOrigin, MalformedTextIsRejectedQuotingIt) {
  for (const char* text : {"47.3,8.5", "47.3,8.5,400,1", "north,8.5,400", "47.3,,400", ""}) {
    try {
      flight_plan::parseGeodeticOrigin(text);
      FAIL() << "accepted \"" << text << "\"";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find('"' + std::string(text) + '"'), std::string::npos)
          << e.what();
    }
  }
  EXPECT_THROW(flight_plan::parseGeodeticOrigin("95,8.5,400"), std::invalid_argument);
}

TEST(CompassHeading, IsNinetyDegreesMinusEnuYaw) {
  EXPECT_NEAR(flight_plan::compassHeadingDeg(0.0), 90.0, 1e-12);            // east
  EXPECT_NEAR(flight_plan::compassHeadingDeg(M_PI / 2), 0.0, 1e-12);        // north
  EXPECT_NEAR(flight_plan::compassHeadingDeg(M_PI), 270.0, 1e-12);          // west
  EXPECT_NEAR(flight_plan::compassHeadingDeg(-M_PI / 2), 180.0, 1e-12);     // south
  EXPECT_NEAR(flight_plan::compassHeadingDeg(3 * M_PI / 4), 315.0, 1e-12);  // north-west
  for (double yaw = -10.0; yaw <= 10.0; yaw += 0.01) {
    const double h = flight_plan::compassHeadingDeg(yaw);
    EXPECT_GE(h, 0.0);
    EXPECT_LT(h, 360.0);
  }
}
