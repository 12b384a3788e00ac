#include <gtest/gtest.h>
#include <ompl/util/RandomNumbers.h>

#include <random>
#include <stdexcept>

#include "planning/path_planner.hpp"
#include "planning_world.hpp"

using planning::Path;
using planning::PathPlanner;
using namespace planning_test;

namespace {

// OMPL's global seed, before anything draws from it (each query also seeds its own samplers).
const bool kSeeded = (ompl::RNG::setSeed(42), true);

/// Every point of the path, 5 cm apart, is free by the brute-force voxel check and keeps the
/// inflated radius from the analytic world's boxes.
void expectCollisionFree(const Path& path) {
  const auto shape = vehicle();
  for (std::size_t i = 1; i < path.size(); ++i) {
    const int n = std::max(1, int(std::ceil((path[i] - path[i - 1]).norm() / 0.05)));
    for (int k = 0; k <= n; ++k) {
      const Eigen::Vector3d p = path[i - 1] + (path[i] - path[i - 1]) * (double(k) / n);
      ASSERT_FALSE(synthetic::bruteForceCollides(map(), shape, mapping::UnknownPolicy::Pessimistic, p, -0.01))
          << "segment " << i << " at " << p.transpose();
      ASSERT_GT(clearance(p), shape.size.x() + shape.safety_margin - 0.01) << p.transpose();
    }
  }
}

Eigen::Vector3d randomValid(const PathPlanner& planner, std::mt19937& rng) {
  std::uniform_real_distribution<double> ux(0, 16), uz(0, 6);
  for (;;) {
    const Eigen::Vector3d p(ux(rng), ux(rng), uz(rng));
    if (planner.isValid(p)) return p;
  }
}

}  // namespace

// The style of OMPL's own statistical planner tests: many random feasible queries, a success rate.
TEST(PathPlanner, SolvesRandomQueriesInAClutteredWorldWithoutCollision) {
  ASSERT_TRUE(kSeeded);
  const mapping::CollisionModel model(map(), vehicle(), mapping::UnknownPolicy::Pessimistic);
  const PathPlanner planner(model, params());
  std::mt19937 rng(1);
#if defined(__SANITIZE_ADDRESS__)
  const int queries = 30, checked = 5;
#else
  const int queries = 100, checked = 25;
#endif
  int solved = 0, detours = 0;
  for (int q = 0; q < queries; ++q) {
    const Eigen::Vector3d a = randomValid(planner, rng), b = randomValid(planner, rng);
    const auto path = planner.plan(a, b, std::uint32_t(q));
    if (!path) continue;
    ++solved;
    detours += path->size() > 2;
    ASSERT_GE(path->size(), 2u);
    EXPECT_EQ(path->front(), a);
    EXPECT_EQ(path->back(), b);
    for (std::size_t i = 1; i < path->size(); ++i) {
      ASSERT_TRUE(planner.isMotionValid((*path)[i - 1], (*path)[i]));
    }
    if (q < checked) expectCollisionFree(*path);
  }
  EXPECT_GE(solved, int(0.95 * queries));
  EXPECT_GT(detours, queries / 5);  // the world is cluttered: many queries need more than a line
}

TEST(PathPlanner, SameSeedSamePath) {
  const mapping::CollisionModel model(map(), vehicle(), mapping::UnknownPolicy::Pessimistic);
  const PathPlanner planner(model, params());
  std::mt19937 rng(9);
  for (int q = 0; q < 5; ++q) {
    const Eigen::Vector3d a = randomValid(planner, rng), b = randomValid(planner, rng);
    EXPECT_EQ(planner.plan(a, b, 7), planner.plan(a, b, 7));
  }
}

TEST(PathPlanner, OptimisingPlannersFindCollisionFreePaths) {
  const mapping::CollisionModel model(map(), vehicle(), mapping::UnknownPolicy::Pessimistic);
  for (const char* name : {"InformedRRTstar", "BITstar"}) {
    auto p = params();
    p.planner = name;
    p.time_budget_s = 0.2;
    const PathPlanner planner(model, p);
    std::mt19937 rng(4);
    int solved = 0;
    for (int q = 0; q < 4; ++q) {
      const Eigen::Vector3d a = randomValid(planner, rng), b = randomValid(planner, rng);
      if (const auto path = planner.plan(a, b)) {
        ++solved;
        expectCollisionFree(*path);
      }
    }
    EXPECT_GE(solved, 3) << name;
  }
}

TEST(PathPlanner, StartInCollisionOrOutsideTheBoxIsAClearError) {
  const mapping::CollisionModel model(map(), vehicle(), mapping::UnknownPolicy::Pessimistic);
  const PathPlanner planner(model, params());
  std::mt19937 rng(2);
  const Eigen::Vector3d free = randomValid(planner, rng);
  const synthetic::Box& pillar = world().obstacles.front();
  const Eigen::Vector3d inside = 0.5 * (pillar.lo + pillar.hi);
  auto message = [&](const Eigen::Vector3d& s, const Eigen::Vector3d& g) -> std::string {
    try {
      planner.plan(s, g);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(message(inside, free).find("start"), std::string::npos);
  EXPECT_NE(message(inside, free).find("in collision"), std::string::npos);
  EXPECT_NE(message(free, inside).find("goal"), std::string::npos);
  EXPECT_NE(message({-3, 5, 2}, free).find("outside the planning box"), std::string::npos);
  EXPECT_NE(message(free, {5, 5, 60}).find("outside the planning box"), std::string::npos);
}

TEST(PathPlanner, RejectsBadParameters) {
  const mapping::CollisionModel model(map(), vehicle(), mapping::UnknownPolicy::Pessimistic);
  auto p = params();
  p.motion_resolution_m = 0.2;  // coarser than half of a 0.25 m cell
  EXPECT_THROW(PathPlanner(model, p), std::invalid_argument);
  p = params();
  p.planner = "PRM";
  EXPECT_THROW(PathPlanner(model, p), std::invalid_argument);
  p = params();
  p.box_max.z() = p.box_min.z();
  EXPECT_THROW(PathPlanner(model, p), std::invalid_argument);
  p = params();
  p.limits.vmax = 0.0;
  EXPECT_THROW(PathPlanner(model, p), std::invalid_argument);
}
