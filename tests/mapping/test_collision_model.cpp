#include <gtest/gtest.h>

#include <algorithm>
#include <future>
#include <random>
#include <stdexcept>
#include <vector>

#include "../planning/synthetic_world.hpp"
#include "mapping/collision_model.hpp"

using mapping::CollisionModel;
using mapping::UnknownPolicy;
using mapping::VehicleShape;
using Kind = mapping::VehicleShape::Kind;

namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr int kRays = 3000;
#else
constexpr int kRays = 12000;
#endif

/// One cluttered, scanned room shared by the tests (scanning is the slow part).
const mapping::OccupancyMap& room() {
  static const mapping::OccupancyMap map = [] {
    const auto w = synthetic::clutteredRoom({0, 0, 0}, {10, 10, 5}, 12, 7);
    return synthetic::scanWorld(w, synthetic::scanOrigins(w, 2, 2, 2.5), kRays, 0.25);
  }();
  return map;
}

VehicleShape shapeOf(Kind kind) {
  VehicleShape s;
  s.kind = kind;
  s.size = kind == Kind::Sphere ? Eigen::Vector3d(0.35, 0, 0) : Eigen::Vector3d(0.4, 0.3, 0.2);
  s.safety_margin = 0.1;
  return s;
}

struct Case {
  Kind kind;
  UnknownPolicy policy;
};

class AgainstBruteForce : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(AgainstBruteForce, StateChecksAgreeWithVoxelEnumeration) {
  const auto [kind, policy] = GetParam();
  const VehicleShape shape = shapeOf(kind);
  const CollisionModel model(room(), shape, policy);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.5, 10.5), uz(-0.5, 5.5);
  int compared = 0, collisions = 0;
  for (int i = 0; i < 1500; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), uz(rng));
    // Skip poses within 1 cm of touching a voxel: there "touches" is a matter of rounding.
    const bool inner = synthetic::bruteForceCollides(room(), shape, policy, p, -0.01);
    const bool outer = synthetic::bruteForceCollides(room(), shape, policy, p, +0.01);
    if (inner != outer) continue;
    ++compared;
    collisions += inner;
    EXPECT_EQ(model.isFree(p), !inner) << "at " << p.transpose();
  }
  EXPECT_GT(compared, 1300);
  EXPECT_GT(collisions, 100);
  EXPECT_LT(collisions, compared - 100);
}

TEST_P(AgainstBruteForce, SegmentChecksAgreeWithDenseSampling) {
  const auto [kind, policy] = GetParam();
  const VehicleShape shape = shapeOf(kind);
  const CollisionModel model(room(), shape, policy);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.5, 9.5), uz(0.5, 4.5), ud(-1.5, 1.5);
  int compared = 0, blocked = 0;
  for (int i = 0; i < 150; ++i) {
    const Eigen::Vector3d a(u(rng), u(rng), uz(rng));
    const Eigen::Vector3d b = a + Eigen::Vector3d(ud(rng), ud(rng), ud(rng));
    bool inner = false, outer = false;
    for (int k = 0; k <= 300; ++k) {
      const Eigen::Vector3d p = a + (b - a) * (k / 300.0);
      inner |= synthetic::bruteForceCollides(room(), shape, policy, p, -0.02);
      outer |= synthetic::bruteForceCollides(room(), shape, policy, p, +0.02);
    }
    if (inner != outer) continue;
    ++compared;
    blocked += inner;
    EXPECT_EQ(model.isSegmentFree(a, b, 0.1), !inner) << a.transpose() << " -> " << b.transpose();
  }
  EXPECT_GT(compared, 80);
  EXPECT_GT(blocked, 10);
  EXPECT_LT(blocked, compared - 10);
}

INSTANTIATE_TEST_SUITE_P(Shapes, AgainstBruteForce,
                         ::testing::Values(Case{Kind::Sphere, UnknownPolicy::Pessimistic},
                                           Case{Kind::Sphere, UnknownPolicy::Optimistic},
                                           Case{Kind::Box, UnknownPolicy::Pessimistic},
                                           Case{Kind::Box, UnknownPolicy::Optimistic},
                                           Case{Kind::Cylinder, UnknownPolicy::Pessimistic},
                                           Case{Kind::Cylinder, UnknownPolicy::Optimistic}));

TEST(CollisionModel, UnknownSpaceFollowsThePolicyAndTheFreeBubble) {
  const mapping::OccupancyMap empty(0.2);
  CollisionModel pessimistic(empty, VehicleShape{}, UnknownPolicy::Pessimistic);
  const CollisionModel optimistic(empty, VehicleShape{}, UnknownPolicy::Optimistic);
  const Eigen::Vector3d p(1, 2, 3);
  EXPECT_TRUE(optimistic.isFree(p));
  EXPECT_FALSE(pessimistic.isFree(p));
  pessimistic.setFreeBubble(p, 1.5);
  EXPECT_TRUE(pessimistic.isFree(p));
  EXPECT_TRUE(pessimistic.isSegmentFree(p, p + Eigen::Vector3d(0.3, 0, 0), 0.1));
  EXPECT_FALSE(pessimistic.isFree(p + Eigen::Vector3d(0.8, 0, 0)));  // sticks out of the bubble
  pessimistic.setFreeBubble(p, 0.0);
  EXPECT_FALSE(pessimistic.isFree(p));
}

TEST(CollisionModel, SeesMapUpdatesAfterSync) {
  mapping::OccupancyMap map(0.2);
  CollisionModel model(map, VehicleShape{}, UnknownPolicy::Optimistic);
  const Eigen::Vector3d p(0.05, 0.05, 2.05);
  EXPECT_TRUE(model.isFree(p));
  mapping::Scan scan;
  scan.origin = {0.05, 0.05, 6.0};
  scan.hits = {p};
  map.insertScan(scan);
  model.sync();
  EXPECT_FALSE(model.isFree(p));
  EXPECT_FALSE(model.isFree(p + Eigen::Vector3d(0.75, 0, 0)));  // radius 0.5 + margin 0.3
  EXPECT_TRUE(model.isFree(p + Eigen::Vector3d(1.0, 0, 0)));
  EXPECT_FALSE(model.isSegmentFree(p + Eigen::Vector3d(-2, 0, 0), p + Eigen::Vector3d(2, 0, 0), 0.1));
}

TEST(CollisionModel, PessimisticModelForgetsWhatWasUnknownAfterSync) {
  const synthetic::World hall{{0, 0, 0}, {8, 8, 3}, {}};
  mapping::OccupancyMap map = synthetic::scanWorld(hall, {{1.5, 1.5, 1.5}}, 400, 0.25);
  CollisionModel model(map, VehicleShape{}, UnknownPolicy::Pessimistic);
  const Eigen::Vector3d far(6.5, 6.5, 1.5);  // sparse beams there leave unknown cells between them
  const auto brute = [&] { return synthetic::bruteForceCollides(map, model.shape(), UnknownPolicy::Pessimistic, far); };
  ASSERT_TRUE(brute());
  EXPECT_FALSE(model.isFree(far));
  synthetic::scanInto(map, hall, {{6.5, 6.5, 1.5}, {6.0, 6.8, 1.2}}, 4000);
  model.sync();
  ASSERT_FALSE(brute());
  EXPECT_TRUE(model.isFree(far));
}

// The memo of complete subtrees is filled by whichever thread gets there first: eight threads
// checking the same poses at once on a fresh model answer as one thread on another fresh one.
TEST(CollisionModel, ThreadsCheckingAtOnceAnswerAsOneThread) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 10.0), uz(0.0, 5.0);
  std::vector<Eigen::Vector3d> poses(4000);
  for (auto& p : poses) p = {u(rng), u(rng), uz(rng)};
  const VehicleShape shape = shapeOf(Kind::Box);
  const CollisionModel single(room(), shape, UnknownPolicy::Pessimistic);
  std::vector<char> alone(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) alone[i] = single.isFree(poses[i]);
  ASSERT_GT(std::count(alone.begin(), alone.end(), 1), 0);
  ASSERT_GT(std::count(alone.begin(), alone.end(), 0), 0);
  const CollisionModel shared(room(), shape, UnknownPolicy::Pessimistic);
  constexpr std::size_t kThreads = 8;
  std::vector<std::future<std::vector<char>>> parts;
  // Every thread checks every pose, each starting elsewhere, so that they race for the memo.
  for (std::size_t t = 0; t < kThreads; ++t) {
    parts.push_back(std::async(std::launch::async, [&, t] {
      std::vector<char> free(poses.size());
      for (std::size_t k = 0; k < poses.size(); ++k) {
        const std::size_t i = (k + t * poses.size() / kThreads) % poses.size();
        free[i] = shared.isFree(poses[i]);
      }
      return free;
    }));
  }
  for (auto& part : parts) EXPECT_EQ(part.get(), alone);
}

TEST(CollisionModel, RejectsBadShapes) {
  const mapping::OccupancyMap map(0.2);
  VehicleShape s;
  s.size.x() = 0.0;
  EXPECT_THROW(CollisionModel(map, s, UnknownPolicy::Optimistic), std::invalid_argument);
  s = VehicleShape{};
  s.safety_margin = -0.1;
  EXPECT_THROW(CollisionModel(map, s, UnknownPolicy::Optimistic), std::invalid_argument);
  s = VehicleShape{};
  s.kind = Kind::Box;
  s.size.y() = -1.0;
  EXPECT_THROW(CollisionModel(map, s, UnknownPolicy::Optimistic), std::invalid_argument);
  const CollisionModel ok(map, VehicleShape{}, UnknownPolicy::Optimistic);
  EXPECT_THROW(ok.isSegmentFree({0, 0, 0}, {1, 0, 0}, 0.0), std::invalid_argument);
}
