#include <gtest/gtest.h>

#include <stdexcept>

#include "mapping/occupancy_map.hpp"

using mapping::Occupancy;

TEST(OccupancyMap, RayClearsFreeSpaceAndMarksItsHit) {
  mapping::OccupancyMap map(0.25);
  mapping::Scan scan;
  scan.origin = {0.0, 0.0, 10.0};
  scan.hits = {{0.0, 0.0, 0.1}, {4.0, 0.0, 0.1}};
  map.insertScan(scan);
  EXPECT_EQ(map.occupancy({0.0, 0.0, 0.1}), Occupancy::Occupied);
  EXPECT_EQ(map.occupancy({0.0, 0.0, 5.0}), Occupancy::Free);
  EXPECT_EQ(map.occupancy({2.0, 0.0, 5.05}), Occupancy::Free);
  EXPECT_EQ(map.occupancy({-5.0, -5.0, 5.0}), Occupancy::Unknown);
}

TEST(OccupancyMap, RejectsNonPositiveResolution) {
  EXPECT_THROW(mapping::OccupancyMap(0.0), std::invalid_argument);
  EXPECT_THROW(mapping::OccupancyMap(-1.0), std::invalid_argument);
}
