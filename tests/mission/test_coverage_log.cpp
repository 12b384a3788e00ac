#include <gtest/gtest.h>

#include <stdexcept>

#include "mission/coverage_log.hpp"

TEST(CoverageLog, TimeToCoverageInterpolatesBetweenSamples) {
  mission::CoverageLog log;
  log.add({0.0, 0.0, 0.0});
  log.add({10.0, 0.4, 0.2});
  log.add({20.0, 0.6, 0.5});
  log.add({30.0, 0.9, 0.7});
  EXPECT_NEAR(*log.timeToSurface(0.5), 15.0, 1e-9);
  EXPECT_NEAR(*log.timeToSurface(0.8), 26.666666666, 1e-6);
  EXPECT_NEAR(*log.timeToSurface(0.4), 10.0, 1e-9);
  EXPECT_FALSE(log.timeToSurface(0.95).has_value());
}

TEST(CoverageLog, RejectsSamplesGoingBackInTime) {
  mission::CoverageLog log;
  log.add({5.0, 0.1, 0.1});
  EXPECT_THROW(log.add({4.0, 0.2, 0.2}), std::invalid_argument);
  EXPECT_EQ(log.samples().size(), 1u);
}
