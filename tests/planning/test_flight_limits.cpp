#include <gtest/gtest.h>

#include <cmath>

#include "planning/flight_limits.hpp"

TEST(FlightTimeLowerBound, IsTheSlowerOfTranslationAndRotation) {
  planning::FlightLimits lim{2.0, 2.0, 0.5};
  EXPECT_DOUBLE_EQ(planning::flightTimeLowerBound(10.0, 0.0, lim), 5.0);
  EXPECT_DOUBLE_EQ(planning::flightTimeLowerBound(0.0, 1.0, lim), 2.0);
  EXPECT_DOUBLE_EQ(planning::flightTimeLowerBound(1.0, 1.0, lim), 2.0);
}

TEST(FlightTimeLowerBound, TurnsTheShortWayRound) {
  planning::FlightLimits lim{2.0, 2.0, 1.0};
  EXPECT_NEAR(planning::flightTimeLowerBound(0.0, 2.0 * M_PI - 0.5, lim), 0.5, 1e-12);
  EXPECT_NEAR(planning::flightTimeLowerBound(0.0, -(2.0 * M_PI - 0.5), lim), 0.5, 1e-12);
}
