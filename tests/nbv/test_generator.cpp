// The particle NBV generator on both backends (GPU cases skip where no device answers).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <stdexcept>

#include "generator_base.hpp"
#include "nbv/cuda_device.hpp"
#include "nbv/generator.hpp"

namespace {

using nbv::Backend;
using Points = std::vector<Eigen::Vector3f>;

struct Hole {
  float cx, cy, half;  ///< square hole of side 2*half
};

/// A ground plane at height z on a square lattice of `spacing`, with square holes.
Points ground(const nbv::Box& box, float z, float spacing, const std::vector<Hole>& holes = {}) {
  Points pts;
  for (float y = box.min.y() + spacing / 2; y < box.max.y(); y += spacing) {
    for (float x = box.min.x() + spacing / 2; x < box.max.x(); x += spacing) {
      const bool inHole = std::any_of(holes.begin(), holes.end(), [&](const Hole& h) {
        return std::abs(x - h.cx) < h.half && std::abs(y - h.cy) < h.half;
      });
      if (!inHole) pts.emplace_back(x, y, z);
    }
  }
  return pts;
}

nbv::Box box(float sx, float sy, float sz) {
  return nbv::Box{Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(sx, sy, sz)};
}

nbv::SimulationParams smallParams(std::uint32_t particles) {
  nbv::SimulationParams p;
  p.particle_count = particles;
  p.view_lift = 1.5f;
  p.view_lift_max = 4.f;
  p.view_clearance = 0.5f;
  p.view_standoff = 0.5f;
  p.merge_radius = 1.0f;
  p.min_gain_events = 5;
  p.check_interval = 50;
  return p;
}

float lowestParticle(const nbv::NbvGenerator& g) {
  float low = 1e9f;
  for (const auto& q : g.particleSample(1u << 20)) low = std::min(low, q.z());
  return low;
}

std::uint64_t totalGain(const nbv::NbvGenerator& g) {
  std::uint64_t n = 0;
  for (const auto& c : g.gainCells()) n += c.count;
  return n;
}

// ---- pure functions ------------------------------------------------------------------------

TEST(HashGrid, LinearAndMortonKeysAreABijectionOntoTheirRange) {
  for (bool morton : {false, true}) {
    nbv::HashGrid g;
    g.geom = nbv::GridGeometry{{0, 0, 0}, {1, 1, 1}, {13, 7, 5}};
    g.morton = morton;
    for (int a = 0; a < 3; ++a) g.bits[a] = nbv::bitsFor(std::uint32_t(g.geom.dims[a] - 1));
    std::vector<bool> seen(g.keyCount(), false);
    for (int z = 0; z < 5; ++z)
      for (int y = 0; y < 7; ++y)
        for (int x = 0; x < 13; ++x) {
          const std::uint32_t k = g.key(nbv::Cell{x, y, z});
          ASSERT_LT(k, g.keyCount()) << "morton " << morton;
          EXPECT_FALSE(seen[k]);
          seen[k] = true;
        }
    EXPECT_EQ(g.key(nbv::Cell{13, 0, 0}), nbv::GridGeometry::kOutside);
    EXPECT_EQ(g.key(nbv::Cell{0, -1, 0}), nbv::GridGeometry::kOutside);
  }
  nbv::HashGrid m;
  m.geom = nbv::GridGeometry{{0, 0, 0}, {1, 1, 1}, {4, 4, 4}};
  m.morton = true;
  m.bits[0] = m.bits[1] = m.bits[2] = 2;
  EXPECT_EQ(m.key(nbv::Cell{1, 0, 0}), 1u);
  EXPECT_EQ(m.key(nbv::Cell{0, 1, 0}), 2u);
  EXPECT_EQ(m.key(nbv::Cell{0, 0, 1}), 4u);
  EXPECT_EQ(m.key(nbv::Cell{2, 0, 0}), 8u);
}

TEST(SpatialHash, CellRangesEqualBruteForceGrouping) {
  for (bool morton : {false, true}) {
    nbv::HashGrid g;
    g.geom = nbv::GridGeometry{{-4, -4, 0}, {0.5f, 0.5f, 0.5f}, {16, 16, 8}};
    g.morton = morton;
    for (int a = 0; a < 3; ++a) g.bits[a] = nbv::bitsFor(std::uint32_t(g.geom.dims[a] - 1));
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-4.5f, 4.5f);
    std::vector<nbv::Float4> pts(5000);
    for (auto& p : pts) p = nbv::Float4{u(rng), u(rng), u(rng) + 2.f, 0.f};
    std::vector<std::uint64_t> keys;
    std::vector<std::uint32_t> start(g.keyCount(), nbv::Tables::kEmpty), stop(g.keyCount(), 0), occupied;
    for (int round = 0; round < 2; ++round) {  // the second round resets the first's ranges
      if (round == 1) std::shuffle(pts.begin(), pts.end(), rng), pts.resize(3000);
      nbv::detail::sortByCell(g, pts.data(), std::uint32_t(pts.size()), 2, keys, start, stop, occupied);
      std::map<std::uint32_t, std::multiset<std::uint32_t>> brute;
      for (std::uint32_t i = 0; i < pts.size(); ++i) {
        const std::uint32_t k = g.keyOf(pts[i].x, pts[i].y, pts[i].z);
        if (k != nbv::GridGeometry::kOutside) brute[k].insert(i);
      }
      for (std::uint32_t k = 0; k < g.keyCount(); ++k) {
        const auto it = brute.find(k);
        if (it == brute.end()) {
          EXPECT_EQ(start[k], nbv::Tables::kEmpty) << "key " << k;
          continue;
        }
        std::multiset<std::uint32_t> got;
        for (std::uint32_t j = start[k]; j < stop[k]; ++j) got.insert(std::uint32_t(keys[j] & 0xffffffffu));
        EXPECT_EQ(got, it->second) << "key " << k;
      }
    }
  }
}

TEST(Dem, ForcesAreSymmetricAndVanishBeyondContact) {
  const nbv::Float3 a{0.1f, 0.2f, 0.3f}, b{0.4f, 0.1f, 0.5f};
  const nbv::Float3 va{1.f, 0.f, -2.f}, vb{-0.5f, 0.3f, 0.f};
  const auto fab = nbv::demAcceleration(b - a, vb - va, 0.5f, 2000.f, 3.f, 1.f, 0.5f);
  const auto fba = nbv::demAcceleration(a - b, va - vb, 0.5f, 2000.f, 3.f, 1.f, 0.5f);
  EXPECT_NEAR(fab.x, -fba.x, 1e-3f);
  EXPECT_NEAR(fab.y, -fba.y, 1e-3f);
  EXPECT_NEAR(fab.z, -fba.z, 1e-3f);
  EXPECT_GT(std::abs(fab.x) + std::abs(fab.y) + std::abs(fab.z), 1.f);
  // Repulsive along the line of centres when at rest.
  const auto rest = nbv::demAcceleration(nbv::Float3{0.4f, 0, 0}, nbv::Float3{0, 0, 0}, 0.5f, 2000.f, 3.f, 0, 0);
  EXPECT_LT(rest.x, 0.f);
  const auto apart = nbv::demAcceleration(nbv::Float3{0.5001f, 0, 0}, va, 0.5f, 2000.f, 3.f, 1.f, 0.5f);
  EXPECT_EQ(apart.x, 0.f);
  EXPECT_EQ(apart.y, 0.f);
  EXPECT_EQ(apart.z, 0.f);
}

TEST(Params, BadFieldsAreNamed) {
  const nbv::Box b = box(8, 8, 6);
  const auto expectNamed = [&](nbv::SimulationParams p, const std::string& field, nbv::Box bx) {
    try {
      nbv::validate(p, bx);
      ADD_FAILURE() << field << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  nbv::SimulationParams p;
  p.hash_cell_size = 0.3f;  // < 2r
  expectNamed(p, "hash_cell_size", b);
  p = {};
  p.particle_radius = -1.f;
  expectNamed(p, "particle_radius", b);
  p = {};
  p.collider_min_distance = 0.6f;  // >= 2r
  expectNamed(p, "collider_min_distance", b);
  p = {};
  p.timestep = 0.1f;  // spring too stiff for it
  expectNamed(p, "spring", b);
  p = {};
  p.lanes_per_particle = 6;  // not a power of two
  expectNamed(p, "lanes_per_particle", b);
  p.lanes_per_particle = 64;  // more than a warp
  expectNamed(p, "lanes_per_particle", b);
  p = {};
  expectNamed(p, "Box", nbv::Box{Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(1, -1, 1)});
  EXPECT_THROW(nbv::NbvGenerator::create(Backend::Cpu, p, nbv::Box{}), std::invalid_argument);
}

TEST(Memory, PaperExampleIsEstimated) {
  // 64k colliders, 128k particles, hash grid 128x64x128, gain grid 256x32x256 (Table I).
  nbv::SimulationParams p;
  p.particle_count = 131072;
  p.particle_radius = 0.25f;
  p.gain_cell_horizontal = 0.25f;
  p.gain_cell_vertical = 1.f;
  const nbv::Box b = box(64, 64, 32);
  const auto m = nbv::estimateMemory(p, b, 65536);
  const std::size_t hashCells = 128u * 128u * 64u;
  EXPECT_EQ(m.hash_tables, hashCells * 16);
  EXPECT_EQ(m.gain_grid, std::size_t(256) * 256 * 32 * 16);
  EXPECT_GT(m.total(), m.hash_tables + m.gain_grid);
}

// ---- both backends ---------------------------------------------------------------------------

class Generator : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override {
    if (GetParam() == Backend::Cuda && !nbv::queryCudaDevice()) GTEST_SKIP() << "no CUDA device answers";
  }
  std::unique_ptr<nbv::NbvGenerator> make(const nbv::SimulationParams& p, const nbv::Box& b) {
    return nbv::NbvGenerator::create(GetParam(), p, b);
  }
};

TEST_P(Generator, CollidersAreDownsampledAndAddedIncrementally) {
  const nbv::Box b = box(8, 8, 6);
  auto g = make(smallParams(64), b);
  const float d = nbv::colliderMinDistance(smallParams(64));
  const Points dense = ground(b, 1.f, d / 3);
  g->addColliders(dense);
  const std::size_t kept = g->colliderCount();
  EXPECT_LT(kept, dense.size() / 4);
  EXPECT_GT(kept, dense.size() / 30);
  g->addColliders(dense);  // nothing new
  EXPECT_EQ(g->colliderCount(), kept);
  g->addColliders({Eigen::Vector3f(4, 4, 3), Eigen::Vector3f(4, 4, 3.01f), Eigen::Vector3f(50, 0, 1)});
  EXPECT_EQ(g->colliderCount(), kept + 1);  // one kept, one too close, one outside b
}

TEST_P(Generator, ParticleRestsOnADensePlaneFor10kSteps) {
  const nbv::Box b = box(3, 3, 4);
  nbv::SimulationParams p = smallParams(8);
  auto g = make(p, b);
  g->addColliders(ground(b, 1.f, nbv::colliderMinDistance(p)));  // spacing d
  g->runSteps(10000);
  EXPECT_GT(lowestParticle(*g), 1.f);
  for (const auto& q : g->particleSample(8)) EXPECT_LT(q.z(), 1.f + 0.35f + 0.5f);  // resting on it
  EXPECT_EQ(totalGain(*g), 0u);
}

nbv::SimulationParams holeParams() {
  nbv::SimulationParams p = smallParams(12);
  p.collider_min_distance = 0.1f;  // a fine plane, so the hole's width is what matters
  return p;
}

TEST_P(Generator, HoleWiderThanTheParticleLetsItThrough) {
  const nbv::Box b = box(2, 2, 4);
  auto g = make(holeParams(), b);
  g->addColliders(ground(b, 1.f, 0.12f, {Hole{1.f, 1.f, 2.f * 0.25f}}));  // 1.0 m = 4r
  g->runSteps(3000);
  EXPECT_GT(totalGain(*g), 0u);
}

TEST_P(Generator, HoleNarrowerThanTheParticleHoldsIt) {
  const nbv::Box b = box(2, 2, 4);
  auto g = make(holeParams(), b);
  g->addColliders(ground(b, 1.f, 0.12f, {Hole{1.f, 1.f, 0.9f * 0.25f}}));  // 0.45 m < 2r
  g->runSteps(3000);
  EXPECT_EQ(totalGain(*g), 0u);
  EXPECT_GT(lowestParticle(*g), 1.f);
}

TEST_P(Generator, WatertightCloudGivesNoGain) {
  const nbv::Box b = box(6, 6, 5);
  nbv::SimulationParams p = smallParams(300);
  p.max_steps = 1200;
  auto g = make(p, b);
  g->addColliders(ground(b, 1.f, nbv::colliderMinDistance(p)));
  const nbv::NbvResult r = g->run(Eigen::Vector3f(3, 3, 4));
  EXPECT_EQ(r.gain_events, 0u);
  EXPECT_TRUE(r.viewpoints.empty());
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.steps, 1200);
}

TEST_P(Generator, GroundWithOneHoleRanksTheHoleFirst) {
  const nbv::Box b = box(6, 6, 5);
  nbv::SimulationParams p = smallParams(400);
  p.max_steps = 1500;
  auto g = make(p, b);
  g->addColliders(ground(b, 1.f, nbv::colliderMinDistance(p), {Hole{4.f, 2.f, 0.75f}}));
  const Eigen::Vector3f vehicle(1, 5, 4);
  const nbv::NbvResult r = g->run(vehicle);
  ASSERT_FALSE(r.viewpoints.empty());
  const nbv::Viewpoint& top = r.viewpoints.front();
  EXPECT_EQ(top.rank, 1);
  EXPECT_DOUBLE_EQ(top.normalized_gain, 1.0);
  EXPECT_LT((top.gap.head<2>() - Eigen::Vector2f(4, 2)).norm(), 1.0f);
  EXPECT_NEAR(top.gap.z(), 1.f, 0.5f);
  // The view is above the gap, clear of the ground, and looks at the gap.
  EXPECT_GT(top.view_position.z(), top.gap.z() + 1.f);
  const Eigen::Vector2f look = (top.gap - top.view_position).head<2>();
  EXPECT_NEAR(std::atan2(look.y(), look.x()), top.yaw, 1e-3f);
  EXPECT_GT(r.steps, 0);
  EXPECT_GT(r.device_bytes, 0u);
  EXPECT_EQ(r.cell_list_overflows, 0u);
  // The gain read after the run is the one its ranking used, at a check: the GPU runs the
  // next check interval before the host ranks one, and those steps do not count.
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.steps % static_cast<int>(p.check_interval), 0);
  EXPECT_EQ(totalGain(*g), r.gain_events);
}

TEST_P(Generator, PouringOverTheCloudFindsTheHoleBeforeAWholeFallCouldReachTheFloor) {
  // A 40 m tall box, ground at 10 m: falling from b's top to its floor takes at least
  // 40 m / (0.25 r per step) = 640 steps. In 500 steps the paper's whole fall can have no
  // gain; particles poured over the cloud have found the hole.
  const nbv::Box b = box(6, 6, 40);
  for (bool skip : {false, true}) {
    nbv::SimulationParams p = smallParams(400);
    p.max_steps = 500;
    p.min_gain_events = 1000000;  // the whole budget, no convergence
    p.skip_free_fall = skip;
    auto g = make(p, b);
    g->addColliders(ground(b, 10.f, nbv::colliderMinDistance(p), {Hole{4.f, 2.f, 0.75f}}));
    const nbv::NbvResult r = g->run(Eigen::Vector3f(1, 5, 30));
    if (!skip) {
      EXPECT_EQ(r.gain_events, 0u);
      continue;
    }
    EXPECT_GT(r.gain_events, 10u) << r.gain_events;
    ASSERT_FALSE(r.viewpoints.empty());
    EXPECT_LT((r.viewpoints.front().gap.head<2>() - Eigen::Vector2f(4, 2)).norm(), 1.25f);
  }
}

TEST(FreeFall, ColumnSpansReachAroundTheCollidersAndDrainEmptyColumns) {
  nbv::SimulationParams p;
  p.free_fall_clearance = 1.f;
  p.free_fall_reach = 1.f;  // two columns of 0.5 m
  const nbv::Box b = box(10, 10, 20);
  const nbv::detail::Geometry g = nbv::detail::makeGeometry(p, b);
  nbv::detail::ColumnExtremes extremes(g.hash);
  extremes.add(g.hash, {{2.2f, 2.2f, 5.f, 0.f}});
  extremes.add(g.hash, {{2.3f, 2.4f, 7.f, 0.f}});  // a later round's collider in the same column
  const auto spans = nbv::detail::columnSpans(g.hash, extremes, p, b);
  const int nx = g.hash.geom.dims[0];
  const auto at = [&](int x, int y) { return spans[std::size_t(y) * nx + x]; };
  EXPECT_FLOAT_EQ(at(4, 4).top, 8.f);     // the collider's own column: highest 7 + 1
  EXPECT_FLOAT_EQ(at(4, 4).bottom, 4.f);  // lowest 5 - 1
  EXPECT_FLOAT_EQ(at(6, 2).top, 8.f);     // two columns away in x and y: still near
  EXPECT_EQ(at(7, 4).bottom, std::numeric_limits<float>::infinity());  // three away: drains
  // Particles are poured just above the span's top; one below its bottom has passed the cloud.
  EXPECT_FLOAT_EQ(nbv::pourHeight(g.step, g.hash.geom, spans.data(), 2.2f, 2.2f), 8.f);
  EXPECT_FLOAT_EQ(nbv::pourHeight(g.step, g.hash.geom, nullptr, 2.2f, 2.2f), 20.f - p.particle_radius);
  nbv::Float4 pos{}, vel{}, col{};
  for (std::uint32_t spawn : {1u, 2u, 3u}) {
    nbv::spawnParticle(g.step, g.hash.geom, spans.data(), 7, spawn, pos, vel, col);
    const float pour = nbv::pourHeight(g.step, g.hash.geom, spans.data(), pos.x, pos.y);
    EXPECT_LE(pos.z, pour);
    EXPECT_GE(pos.z, pour - 2.f * p.particle_radius);
  }
  const nbv::Tables t{g.hash, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, {}, nullptr, nullptr,
                      spans.data(), nullptr, nullptr, 0};
  EXPECT_TRUE(nbv::passedTheCloud(t, nbv::Float4{2.2f, 2.2f, 3.f, 0.f}));
  EXPECT_FALSE(nbv::passedTheCloud(t, nbv::Float4{2.2f, 2.2f, 6.f, 0.f}));
  EXPECT_TRUE(nbv::passedTheCloud(t, nbv::Float4{4.f, 2.2f, 15.f, 0.f}));  // nothing near: drains
}

// The ranking is compared by place. Two gaps of nearly equal gain at the cut (rank 3 and
// 4 with max_viewpoints = 3) swapping places is no change; a gap of high gain appearing where
// there was none is.
TEST(Convergence, AGapCrossingTheCutIsNoChangeButANewGapIs) {
  nbv::SimulationParams p;
  p.max_viewpoints = 3;
  p.merge_radius = 2.f;
  p.min_gain_events = 0;
  p.convergence_tolerance = 0.1f;
  p.stable_checks = 1;
  using Gaps = std::vector<nbv::detail::GapCluster>;
  const auto at = [](double gain, float x) { return nbv::detail::GapCluster{gain, Eigen::Vector3f(x, 0, 0)}; };
  const Gaps before{at(100, 0), at(80, 10), at(50, 20), at(49, 30)};
  const Gaps swapped{at(100, 0), at(80, 10), at(50, 30), at(49, 20)};
  const Gaps new_gap{at(100, 0), at(80, 10), at(60, 40), at(50, 20)};
  nbv::detail::ConvergenceTracker swap(p);
  EXPECT_FALSE(swap.update(before, 1000));  // nothing to compare with yet
  EXPECT_TRUE(swap.update(swapped, 1000));
  nbv::detail::ConvergenceTracker appear(p);
  appear.update(before, 1000);
  EXPECT_FALSE(appear.update(new_gap, 1000));
  EXPECT_TRUE(appear.update(new_gap, 1000));  // and once it stays, the ranking is stable again
}

// A run that cannot converge ends on its wall-time budget, long before its step budget,
// and between the convergence checks when the backend is slow: 64k particles take some
// 40 ms a step on the CPU of two cores (several ms on many), so one check interval of 100
// steps alone would be far past the 100 ms budget, and so would a batch of 24 steps. It
// ends within a few steps of its budget.
TEST(Termination, TheTimeBudgetEndsARunBetweenChecks) {
  nbv::SimulationParams p;
  p.particle_count = 65536;
  p.max_steps = 1000000;
  p.max_time_ms = 100.0;
  p.min_gain_events = 1000000000;  // it never converges
  const nbv::Box b{Eigen::Vector3f::Zero(), Eigen::Vector3f(64, 64, 64)};
  auto gen = nbv::NbvGenerator::create(nbv::Backend::Cpu, p, b);
  gen->addColliders(ground(b, 10.f, 0.35f));
  const nbv::NbvResult r = gen->run(Eigen::Vector3f(32, 32, 50));
  EXPECT_FALSE(r.converged);
  EXPECT_GT(r.steps, 0);
  EXPECT_LT(r.steps, static_cast<int>(p.check_interval));
  EXPECT_GE(r.compute_ms, p.max_time_ms);
  const double ms_per_step = r.compute_ms / r.steps;
  EXPECT_LT(r.compute_ms, p.max_time_ms + 3.0 * ms_per_step) << r.steps << " steps";
}

TEST(HalfPrecision, RoundTripErrorIsWithinBinary16Resolution) {
  for (float v : {0.f, 0.3f, -1.7f, 12.345f, -31.99f, 31.999f}) {
    const float back = nbv::halfToFloat(nbv::floatToHalf(v));
    EXPECT_NEAR(back, v, std::max(1e-4f, std::abs(v) * (1.f / 2048.f))) << v;
  }
}

TEST_P(Generator, OfTwoHolesTheWiderGainsMore) {
  const nbv::Box b = box(8, 6, 5);
  nbv::SimulationParams p = smallParams(600);
  p.max_steps = 1500;
  p.min_gain_events = 1000000;  // run the whole budget
  p.merge_radius = 2.5f;        // a hole's rim is one NBV (the wide rim spreads over many cells)
  auto g = make(p, b);
  g->addColliders(ground(b, 1.f, nbv::colliderMinDistance(p), {Hole{2.f, 3.f, 0.5f}, Hole{6.f, 3.f, 1.0f}}));
  const nbv::NbvResult r = g->run(Eigen::Vector3f(4, 3, 4));
  ASSERT_GE(r.viewpoints.size(), 2u);
  EXPECT_LT((r.viewpoints[0].gap.head<2>() - Eigen::Vector2f(6, 3)).norm(), 1.2f);
  EXPECT_LT((r.viewpoints[1].gap.head<2>() - Eigen::Vector2f(2, 3)).norm(), 1.2f);
  EXPECT_GT(r.viewpoints[0].gain, r.viewpoints[1].gain);
}

INSTANTIATE_TEST_SUITE_P(Backends, Generator, ::testing::Values(Backend::Cpu, Backend::Cuda),
                         [](const auto& info) { return info.param == Backend::Cpu ? "cpu" : "cuda"; });

// ---- CPU specifics and agreement ---------------------------------------------------------------

TEST(CpuBackend, DeterministicForASeedAtAnyThreadCount) {
  const nbv::Box b = box(6, 6, 5);
  std::vector<std::vector<Eigen::Vector3f>> samples;
  for (std::uint32_t threads : {1u, 2u, 3u}) {
    nbv::SimulationParams p = smallParams(3000);
    p.cpu_threads = threads;
    p.seed = 42;
    auto g = nbv::NbvGenerator::create(Backend::Cpu, p, b);
    g->addColliders(ground(b, 1.f, nbv::colliderMinDistance(p), {Hole{3.f, 3.f, 0.75f}}));
    g->runSteps(150);
    samples.push_back(g->particleSample(3000));
  }
  ASSERT_EQ(samples[0].size(), 3000u);
  EXPECT_EQ(samples[0], samples[1]);
  EXPECT_EQ(samples[0], samples[2]);
  nbv::SimulationParams other = smallParams(3000);
  other.seed = 43;
  auto g = nbv::NbvGenerator::create(Backend::Cpu, other, b);
  EXPECT_NE(g->particleSample(3000), samples[0]);
}

TEST(Backends, AutoChoosesCudaOnlyWhereADeviceAnswers) {
  auto g = nbv::NbvGenerator::create(Backend::Auto, smallParams(16), box(4, 4, 4));
  if (nbv::queryCudaDevice()) {
    EXPECT_EQ(g->backendName().rfind("cuda", 0), 0u) << g->backendName();
  } else {
    EXPECT_EQ(g->backendName(), "cpu");
    EXPECT_THROW(nbv::NbvGenerator::create(Backend::Cuda, smallParams(16), box(4, 4, 4)), std::runtime_error);
  }
}

TEST(Backends, GpuStepsMatchCpuSteps) {
  // The same lattice and physics: after a few steps the states agree to float rounding
  // (summation order differs), particle by particle in id order, on every GPU path: sorted
  // ranges with the one-block and the device sort, and cell lists with 1, 8 and 32 lanes
  // per particle, in linear and Morton cell order.
  if (!nbv::queryCudaDevice()) GTEST_SKIP() << "no CUDA device answers";
  const nbv::Box b = box(40, 40, 8);  // room for every lattice layer over the ground
  struct Path {
    std::uint32_t particles, cell_lists, lanes;
    nbv::CellOrder order;
  };
  const std::vector<Path> paths = {{3000, 0, 0, nbv::CellOrder::Linear},     {40000, 0, 0, nbv::CellOrder::Linear},
                                   {3000, 3000, 1, nbv::CellOrder::Linear},  {3000, 3000, 8, nbv::CellOrder::Linear},
                                   {40000, 40000, 32, nbv::CellOrder::Linear}, {3000, 3000, 8, nbv::CellOrder::Morton}};
  for (const Path& path : paths) {
    nbv::SimulationParams p = smallParams(path.particles);
    p.cell_list_max_particles = path.cell_lists;
    p.lanes_per_particle = path.lanes;
    p.cell_order = path.order;
    std::vector<std::vector<Eigen::Vector3f>> states;
    for (Backend be : {Backend::Cpu, Backend::Cuda}) {
      auto g = nbv::NbvGenerator::create(be, p, b);
      g->addColliders(ground(b, 1.f, nbv::colliderMinDistance(p), {Hole{20.f, 20.f, 1.f}}));
      g->runSteps(8);
      states.push_back(g->particleSample(path.particles));
      if (be == Backend::Cuda && path.cell_lists) {
        EXPECT_EQ(g->lanesPerParticle(), path.lanes);
      }
    }
    ASSERT_EQ(states[0].size(), states[1].size());
    float worst = 0;
    for (std::size_t i = 0; i < states[0].size(); ++i) worst = std::max(worst, (states[0][i] - states[1][i]).norm());
    EXPECT_LT(worst, 1e-3f) << path.particles << " particles, cell lists up to " << path.cell_lists << ", "
                            << path.lanes << " lanes";
  }
}

TEST(Backends, AutomaticLanesFillTheDeviceOnce) {
  // Lanes per particle 0: every GPU holds 32 threads for each of a few particles at once;
  // more particles get no more lanes; the sort path runs one thread per particle.
  if (!nbv::queryCudaDevice()) GTEST_SKIP() << "no CUDA device answers";
  const nbv::Box b = box(40, 40, 8);
  const auto lanes = [&](std::uint32_t n, std::uint32_t cell_lists) {
    nbv::SimulationParams p = smallParams(n);
    p.cell_list_max_particles = cell_lists;
    p.lanes_per_particle = 0;
    return nbv::NbvGenerator::create(Backend::Cuda, p, b)->lanesPerParticle();
  };
  EXPECT_EQ(lanes(64, 64), 32u);
  EXPECT_LE(lanes(60000, 60000), lanes(3000, 3000));
  EXPECT_EQ(lanes(3000, 0), 1u);
}

TEST(Backends, CpuAndGpuTopTenOverlapAtLeast80Percent) {
  if (!nbv::queryCudaDevice()) GTEST_SKIP() << "no CUDA device answers";
  const nbv::Box b = box(24, 24, 6);
  std::vector<Hole> holes;
  // Sixteen holes, ten wide and six narrow: the top ten are mostly the wide ones (two CPU seeds
  // share 9), where ten of sixteen drawn at random would share about six. Each hole is one NBV:
  // the merge radius spans the contacts on one hole's rim (at most 2.5 m apart) but never two
  // holes' (4 m or more), so the test compares which holes, not how a wide hole splits.
  for (int k = 0; k < 16; ++k) holes.push_back(Hole{3.f + 6.f * (k % 4), 3.f + 6.f * (k / 4), k % 3 == 0 ? 0.3f : 0.8f});
  nbv::SimulationParams p = smallParams(6000);
  p.max_steps = 1500;
  p.min_gain_events = 1000000;
  p.max_viewpoints = 10;
  p.merge_radius = 3.2f;
  std::vector<std::vector<nbv::Viewpoint>> top;
  for (Backend be : {Backend::Cpu, Backend::Cuda}) {
    auto g = nbv::NbvGenerator::create(be, p, b);
    g->addColliders(ground(b, 1.f, nbv::colliderMinDistance(p), holes));
    top.push_back(g->run(Eigen::Vector3f(12, 12, 5)).viewpoints);
  }
  ASSERT_EQ(top[0].size(), 10u);
  int common = 0;
  for (const auto& c : top[0]) {
    common += std::any_of(top[1].begin(), top[1].end(),
                          [&](const nbv::Viewpoint& v) { return (v.gap - c.gap).norm() < 1.5f; });
  }
  EXPECT_GE(common, 8);
}

}  // namespace

namespace {
/// `n` points drawn uniformly over [0, size) from `seed`.
std::vector<Eigen::Vector3f> uniformPoints(std::size_t n, const Eigen::Vector3f& size, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<Eigen::Vector3f> points;
  for (std::size_t i = 0; i < n; ++i) points.emplace_back(size.x() * u(rng), size.y() * u(rng), size.z() * u(rng));
  return points;
}
}  // namespace

TEST(ColliderSet, KeepsExactlyThePointsFartherThanTheMinimumDistanceFromEveryKeptOne) {
  // Dense points over 6 x 6 x 2 m, kept against a brute-force greedy thinning in the same order.
  const nbv::detail::Geometry g = nbv::detail::makeGeometry(nbv::SimulationParams{}, box(6, 6, 2));
  const float d = 0.4f;
  const std::vector<Eigen::Vector3f> points = uniformPoints(40000, {6, 6, 2}, 11);
  std::vector<Eigen::Vector3f> want;
  for (const Eigen::Vector3f& q : points) {
    const bool near = std::any_of(want.begin(), want.end(), [&](const Eigen::Vector3f& k) { return (k - q).norm() < d; });
    if (!near) want.push_back(q);
  }
  nbv::detail::ColliderSet set(g.hash, d);
  set.add(std::vector<Eigen::Vector3f>(points.begin(), points.begin() + 20000));  // in two batches, as rounds add
  set.add(std::vector<Eigen::Vector3f>(points.begin() + 20000, points.end()));
  ASSERT_EQ(set.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    const nbv::Float4& k = set.points()[i];
    EXPECT_EQ(Eigen::Vector3f(k.x, k.y, k.z), want[i]) << i;
  }
}

TEST(ColliderSet, ThinsALargeBatchInSlabsTheSameOnAnyNumberOfThreads) {
  // 2^20 points over 40 x 6 x 2 m (five slabs): kept colliders d apart, every point within d
  // of one, and the same colliders at 1, 2 and 3 threads.
  const nbv::detail::Geometry g = nbv::detail::makeGeometry(nbv::SimulationParams{}, box(40, 6, 2));
  const float d = 0.4f;
  const std::vector<Eigen::Vector3f> points = uniformPoints(nbv::detail::ColliderSet::kSlabbedBatch, {40, 6, 2}, 5);
  std::vector<nbv::Float4> first;
  for (std::uint32_t threads : {1u, 2u, 3u}) {
    nbv::detail::ColliderSet set(g.hash, d, threads);
    set.add(points);
    if (first.empty()) {
      first = set.points();
      continue;
    }
    ASSERT_EQ(set.size(), first.size()) << threads << " threads";
    for (std::size_t i = 0; i < first.size(); ++i)
      ASSERT_TRUE(set.points()[i].x == first[i].x && set.points()[i].y == first[i].y && set.points()[i].z == first[i].z)
          << threads << " threads, collider " << i;
  }
  // Brute force over a grid of d cells.
  std::map<std::array<int, 3>, std::vector<Eigen::Vector3f>> cells;
  const auto cellOf = [&](const Eigen::Vector3f& q) {
    return std::array<int, 3>{int(std::floor(q.x() / d)), int(std::floor(q.y() / d)), int(std::floor(q.z() / d))};
  };
  for (const nbv::Float4& k : first) cells[cellOf({k.x, k.y, k.z})].emplace_back(k.x, k.y, k.z);
  const auto nearest = [&](const Eigen::Vector3f& q, const Eigen::Vector3f* self) {
    float best = 1e9f;
    const std::array<int, 3> c = cellOf(q);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cells.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == cells.end()) continue;
          for (const Eigen::Vector3f& k : it->second)
            if (&k != self) best = std::min(best, (k - q).norm());
        }
    return best;
  };
  for (const auto& [cell, kept] : cells)
    for (const Eigen::Vector3f& k : kept) ASSERT_GE(nearest(k, &k), d) << k.transpose();
  for (std::size_t i = 0; i < points.size(); i += 97) ASSERT_LT(nearest(points[i], nullptr), d) << points[i].transpose();
}
