#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "mapping/fused_cloud.hpp"
#include "scan_fixtures.hpp"

namespace {

mapping::MapParams params() {
  mapping::MapParams p;
  p.fused_voxel = 0.05;
  p.collider_voxel = 0.2;
  return p;
}

}  // namespace

TEST(FusedCloud, KeepsOnePointPerVoxel) {
  mapping::FusedCloud cloud(params());
  // Three points in one 5 cm voxel, one in the next.
  EXPECT_EQ(cloud.insert(std::vector<Eigen::Vector3d>{{0.01, 0.01, 0.01}, {0.02, 0.03, 0.04}, {0.049, 0.0, 0.0}, {0.051, 0.0, 0.0}}),
            2u);
  EXPECT_EQ(cloud.size(), 2u);
  EXPECT_TRUE(cloud.points()[0].isApprox(Eigen::Vector3f(0.01f, 0.01f, 0.01f)));
  EXPECT_EQ(cloud.insert(std::vector<Eigen::Vector3d>{{0.02, 0.02, 0.02}}), 0u);  // already there
  EXPECT_EQ(cloud.colliderPoints().size(), 1u);  // all four in one 20 cm voxel
}

TEST(FusedCloud, ColliderPointsAreHandedOverOnlyOnce) {
  mapping::FusedCloud cloud(params());
  const auto scans = mapping::test::flight(3, 4);
  cloud.insert(scans[0].hits);
  const auto first = cloud.takeNewColliderPoints();
  ASSERT_FALSE(first.empty());
  EXPECT_EQ(first.size(), cloud.colliderPoints().size());
  EXPECT_TRUE(cloud.takeNewColliderPoints().empty());  // nothing new
  cloud.insert(scans[0].hits);                          // the same scan again: nothing new
  EXPECT_EQ(cloud.pendingColliderPoints(), 0u);
  cloud.insert(scans[1].hits);
  cloud.insert(scans[2].hits);
  const std::size_t pending = cloud.pendingColliderPoints();
  const auto second = cloud.takeNewColliderPoints();
  EXPECT_EQ(second.size(), pending);
  EXPECT_EQ(first.size() + second.size(), cloud.colliderPoints().size());
  // The increment is exactly the tail of the whole cloud.
  for (std::size_t i = 0; i < second.size(); ++i)
    EXPECT_EQ(second[i], cloud.colliderPoints()[first.size() + i]);
  // Collider points keep the minimum spacing: no two in one collider voxel.
  const auto& all = cloud.colliderPoints();
  for (std::size_t i = 0; i < all.size(); ++i)
    for (std::size_t j = i + 1; j < all.size(); ++j)
      ASSERT_FALSE(((all[i] / 0.2f).array().floor() == (all[j] / 0.2f).array().floor()).all()) << i << " " << j;
}

TEST(FusedCloud, DropsNonFiniteAndRejectsFarPoints) {
  mapping::FusedCloud cloud(params());
  EXPECT_EQ(cloud.insert(std::vector<Eigen::Vector3f>{{NAN, 0, 0}, {0, INFINITY, 0}, {1, 1, 1}}), 1u);
  EXPECT_EQ(cloud.droppedNonFinite(), 2u);
  EXPECT_THROW(cloud.insert(std::vector<Eigen::Vector3d>{{1e6, 0, 0}}), std::invalid_argument);
  EXPECT_EQ(cloud.size(), 1u);
}

TEST(ColliderCloud, IsTheFusedCloudsColliderCloudOnAnyNumberOfThreads) {
  // Three million points over 20 x 20 x 3 m, many in shared voxels, a few not finite.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-10.0F, 10.0F);
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 3000000; ++i) points.emplace_back(u(rng), u(rng), 0.15F * u(rng));
  for (int i = 0; i < 5; ++i) points[std::size_t(i) * 500000].x() = std::numeric_limits<float>::quiet_NaN();
  mapping::MapParams params;
  mapping::FusedCloud fused(params);
  fused.insert(points);
  for (int threads : {1, 2, 3}) {
    const std::vector<Eigen::Vector3f> colliders = mapping::colliderCloud(points, params, threads);
    ASSERT_EQ(colliders.size(), fused.colliderPoints().size()) << threads << " threads";
    EXPECT_TRUE(colliders == fused.colliderPoints()) << threads << " threads: not the same points in the same order";
  }
  EXPECT_LT(fused.colliderPoints().size(), points.size() / 2);  // the voxels did merge points
}

TEST(ColliderCloud, RejectsAPointBeyondTheGridsRangeNamingIt) {
  std::vector<Eigen::Vector3f> points(2000000, Eigen::Vector3f(1, 2, 3));
  points[1500000] = Eigen::Vector3f(5e5F, 0, 0);
  try {
    mapping::colliderCloud(points, mapping::MapParams{}, 2);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("(500000, 0, 0)"), std::string::npos) << e.what();
  }
}
