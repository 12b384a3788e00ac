// Simulated sensors: geometry of the beams, noise and dropout statistics, no-returns,
// per-beam timestamps with motion during a sweep, and the estimated pose the map receives.
#include <gtest/gtest.h>

#include <cmath>

#include "sim_world/sensor.hpp"

using namespace sim_world;
using Eigen::Vector3d;

namespace {

World flatGround() {
  return World::fromMesh("flat", makeHeightfield(-200, -200, 200, 200, 4, 4, [](double, double) { return 0.0; }),
                         Eigen::AlignedBox3d(Vector3d(-200, -200, 0), Vector3d(200, 200, 40)));
}

Trajectory hover(const Vector3d& p, double yaw = 0.0) { return Trajectory({{p, yaw, 0.0}, {p, yaw, 100.0}}); }

Hokuyo2DParams noiseless() {
  Hokuyo2DParams p;
  p.noise = {0.0, 0.0};
  return p;
}

}  // namespace

TEST(Hokuyo2D, PushBroomFanDownMatchesFlatGroundAndReportsNoReturns) {
  const World w = flatGround();
  const Hokuyo2D s(noiseless());
  EXPECT_EQ(s.beamCount(), 1081u);
  EXPECT_DOUBLE_EQ(s.rateHz(), 40.0);
  std::mt19937 rng(1);
  const double h = 10.0, sensor_h = h - 0.15;
  const auto scan = s.scan(w, hover(Vector3d(1, 2, h)), 0.0, rng);
  ASSERT_EQ(scan.returns.size(), 1081u);
  int hits = 0;
  for (std::size_t i = 0; i < scan.returns.size(); ++i) {
    const Return& r = scan.returns[i];
    const double a = (-135.0 + 0.25 * i) * M_PI / 180.0;
    EXPECT_TRUE(r.origin.isApprox(Vector3d(1, 2, sensor_h))) << i;
    const bool reaches = std::cos(a) > 0 && sensor_h / std::cos(a) < 30.0;
    ASSERT_EQ(r.hit, reaches) << i;
    const double expected = r.hit ? sensor_h / std::cos(a) : 30.0;
    EXPECT_NEAR((r.end - r.origin).norm(), expected, 1e-3) << i;
    EXPECT_NEAR(r.end.x(), 1.0, 1e-6) << "the fan lies across the flight direction";
    if (r.hit) {
      ++hits;
      EXPECT_NEAR(r.end.z(), 0.0, 1e-3);
    }
  }
  EXPECT_GT(hits, 500);
  EXPECT_LT(hits, 1081) << "beams above the horizon and beyond 30 m give no return";
}

TEST(Hokuyo2D, RangeNoiseHasTheConfiguredSigmaAndNoBias) {
  const World w = flatGround();
  Hokuyo2DParams p = noiseless();
  p.noise.range_sigma = 0.05;
  const Hokuyo2D s(p);
  std::mt19937 rng(2);
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int k = 0; k < 20; ++k) {
    for (const auto& r : s.scan(w, hover(Vector3d(0, 0, 8)), 0.1 * k, rng).returns) {
      if (!r.hit) continue;
      const Vector3d d = (r.end - r.origin).normalized();
      const double truth = -r.origin.z() / d.z();
      const double e = (r.end - r.origin).norm() - truth;
      sum += e;
      sum2 += e * e;
      ++n;
    }
  }
  ASSERT_GT(n, 10000);
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 4 * 0.05 / std::sqrt(n));
  EXPECT_NEAR(sd, 0.05, 0.05 * 0.03);
}

TEST(Hokuyo2D, DropoutRemovesTheConfiguredShareOfBeams) {
  const World w = flatGround();
  Hokuyo2DParams p = noiseless();
  p.noise.dropout = 0.2;
  const Hokuyo2D s(p);
  std::mt19937 rng(3);
  const int scans = 30, total = scans * 1081;
  int kept = 0;
  for (int k = 0; k < scans; ++k) kept += static_cast<int>(s.scan(w, hover(Vector3d(0, 0, 5)), 0.0, rng).returns.size());
  const double expected = 0.8 * total, sd = std::sqrt(total * 0.2 * 0.8);
  EXPECT_NEAR(kept, expected, 4 * sd);
}

TEST(Hokuyo2D, BeamsCarryTheirFiringTimeAndThePoseThen) {
  const World w = flatGround();
  const Hokuyo2D s(noiseless());
  // Flying along +x at 10 m/s: the sweep of 3/4 of 25 ms moves the sensor 18.75 cm.
  const Trajectory fast({{Vector3d(0, 0, 6), 0.0, 0.0}, {Vector3d(100, 0, 6), 0.0, 10.0}});
  std::mt19937 rng(4);
  const auto scan = s.scan(w, fast, 2.0, rng);
  ASSERT_EQ(scan.returns.size(), 1081u);
  EXPECT_DOUBLE_EQ(scan.returns.front().t, 2.0);
  EXPECT_NEAR(scan.returns.back().t - scan.returns.front().t, 0.75 / 40.0, 1e-12);
  for (std::size_t i = 1; i < scan.returns.size(); ++i) EXPECT_GT(scan.returns[i].t, scan.returns[i - 1].t);
  for (const auto& r : scan.returns) {
    EXPECT_NEAR(r.origin.x(), 10.0 * r.t, 1e-9);
    if (r.hit) {
      EXPECT_NEAR(r.end.x(), 10.0 * r.t, 1e-4) << "each beam hits below where the sensor was";
    }
  }
}

TEST(Hokuyo2D, TheMapReceivesTheEstimatedPose) {
  const World w = flatGround();
  const Hokuyo2D s(noiseless());
  const Vector3d p(0, 0, 7), offset(0.5, -0.3, 0.2);
  const std::vector<Pose> truth{{p, 0.0, 0.0}, {p, 0.0, 1.0}};
  const std::vector<Pose> believed{{p + offset, 0.0, 0.0}, {p + offset, 0.0, 1.0}};
  std::mt19937 a(5), b(5);
  const auto exact = s.scan(w, Trajectory(truth), 0.0, a);
  const auto shifted = s.scan(w, Trajectory(truth, believed), 0.0, b);
  ASSERT_EQ(exact.returns.size(), shifted.returns.size());
  for (std::size_t i = 0; i < exact.returns.size(); ++i) {
    EXPECT_TRUE((shifted.returns[i].end - exact.returns[i].end).isApprox(offset, 1e-9)) << i;
    EXPECT_EQ(shifted.returns[i].hit, exact.returns[i].hit);
  }
}

TEST(Hokuyo2D, RotatingAndNoddingMountsTurnTheFan) {
  const World w = flatGround();
  std::mt19937 rng(6);
  Hokuyo2DParams rot = noiseless();
  rot.motion = Hokuyo2DParams::Motion::Rotating;
  rot.motion_rate_hz = 0.25;  // about a quarter turn after 1 s, still turning during the sweep
  for (const auto& r : Hokuyo2D(rot).scan(w, hover(Vector3d(0, 0, 5)), 1.0, rng).returns) {
    // The fan plane, turned by phi about z, holds the direction (-sin phi, cos phi, 0).
    const double phi = 2 * M_PI * 0.25 * r.t;
    const Vector3d d = r.end - r.origin;
    EXPECT_NEAR(d.x() * std::cos(phi) + d.y() * std::sin(phi), 0.0, 1e-6 * d.norm());
    if (r.hit && std::abs(d.y()) > 0.01) {
      EXPECT_LT(std::abs(d.y()), 0.05 * std::abs(d.x())) << "about a quarter turn";
    }
  }
  Hokuyo2DParams nod = noiseless();
  nod.motion = Hokuyo2DParams::Motion::Nodding;
  nod.motion_rate_hz = 0.25;
  nod.nod_amplitude_deg = 30.0;  // fully tilted after 1 s
  const auto scan = Hokuyo2D(nod).scan(w, hover(Vector3d(0, 0, 5)), 1.0, rng);
  const Return& middle = scan.returns[540];
  EXPECT_NEAR(middle.end.x(), -4.85 * std::tan(30.0 * M_PI / 180.0), 0.02);
}

TEST(Hokuyo2D, RejectsBadParameters) {
  Hokuyo2DParams p;
  p.beams = 1;
  EXPECT_THROW(Hokuyo2D{p}, std::invalid_argument);
  p = {};
  p.noise.dropout = 1.5;
  EXPECT_THROW(Hokuyo2D{p}, std::invalid_argument);
  p = {};
  p.max_range = 0.05;
  EXPECT_THROW(Hokuyo2D{p}, std::invalid_argument);
}

TEST(SpinningLidar, SeesTheWallsOfAClosedRoom) {
  const Eigen::AlignedBox3d room(Vector3d(-20, -15, 0), Vector3d(25, 18, 12));
  TriangleMesh m = makeBox(room);
  for (auto& t : m.triangles) std::swap(t[1], t[2]);  // seen from inside
  const World w = World::fromMesh("room", m);
  SpinningLidarParams p;
  p.noise = {};
  const SpinningLidar s(p);
  EXPECT_EQ(s.beamCount(), 16u * 1800u);
  std::mt19937 rng(7);
  const auto scan = s.scan(w, hover(Vector3d(1, 2, 4), 0.6), 0.0, rng);
  ASSERT_EQ(scan.returns.size(), s.beamCount());
  for (const auto& r : scan.returns) {
    ASSERT_TRUE(r.hit);
    const Vector3d e = r.end;
    const double to_wall = std::min({e.x() - room.min().x(), room.max().x() - e.x(), e.y() - room.min().y(),
                                     room.max().y() - e.y(), e.z() - room.min().z(), room.max().z() - e.z()});
    EXPECT_NEAR(to_wall, 0.0, 2e-3);
  }
  EXPECT_NEAR(scan.returns.back().t, 0.1 * 1799.0 / 1800.0, 1e-9);
}

TEST(DepthCamera, MeasuresAWallAheadAndNothingBeyondMaxRange) {
  TriangleMesh wall;
  wall.vertices = {{6, -50, -50}, {6, 50, -50}, {6, 50, 50}, {6, -50, 50}};
  wall.triangles = {{0, 2, 1}, {0, 3, 2}};
  const World w = World::fromMesh("wall", wall);
  DepthCameraParams p;
  p.noise = {};
  const DepthCamera cam(p);
  std::mt19937 rng(8);
  const auto near = cam.scan(w, hover(Vector3d(0, 0, 0)), 0.0, rng);
  ASSERT_EQ(near.returns.size(), 160u * 106u);
  int hits = 0;
  for (const auto& r : near.returns) {
    const Vector3d d = (r.end - r.origin).normalized();
    if (5.9 / d.x() < 10.0) {
      ASSERT_TRUE(r.hit);
      EXPECT_NEAR(r.end.x(), 6.0, 1e-3);
      ++hits;
    } else {
      EXPECT_FALSE(r.hit);
    }
  }
  EXPECT_GT(hits, 10000);
  const auto far = cam.scan(w, hover(Vector3d(-10, 0, 0)), 0.0, rng);
  for (const auto& r : far.returns) {
    EXPECT_FALSE(r.hit);
    EXPECT_NEAR((r.end - r.origin).norm(), 10.0, 1e-9);
  }
}

TEST(Hokuyo2D, ScansAlongAFlightComeAtTheSensorRate) {
  const World w = flatGround();
  const Hokuyo2D s(noiseless());
  const Trajectory t({{Vector3d(0, 0, 5), 0.0, 0.0}, {Vector3d(20, 0, 5), 0.0, 4.0}});
  std::mt19937 rng(9);
  const auto scans = s.scans(w, t, 1.0, 2.0, rng);
  ASSERT_EQ(scans.size(), 40u);
  for (std::size_t k = 0; k < scans.size(); ++k) {
    EXPECT_NEAR(scans[k].t0, 1.0 + k / 40.0, 1e-12);
    EXPECT_NEAR(scans[k].returns.front().origin.x(), 5.0 * scans[k].t0, 1e-9);
  }
}
