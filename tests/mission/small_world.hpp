#pragma once
// The small worlds and light settings of the closed-loop tests: a 24 x 24 x 12 m box over a
// ground slab, home in a free corner at (-9, -9, 0).
#include <string>

#include "config/mission_config.hpp"
#include "sim_world/mesh.hpp"
#include "sim_world/world.hpp"

namespace mission_test {

/// The ground slab, the box and home, with one block on the ground.
inline sim_world::World groundAnd(const std::string& name, const Eigen::AlignedBox3d& block) {
  using Eigen::AlignedBox3d;
  using Eigen::Vector3d;
  sim_world::TriangleMesh mesh = sim_world::makeBox(AlignedBox3d(Vector3d(-14, -14, -1), Vector3d(14, 14, 0)));
  mesh.append(sim_world::makeBox(block));
  return sim_world::World::fromMesh(name, mesh, AlignedBox3d(Vector3d(-12, -12, 0), Vector3d(12, 12, 12)),
                                    Vector3d(-9, -9, 0));
}

/// One block 4 x 8 x 5 m high at x in [2, 6], y in [-4, 4].
inline sim_world::World blockWorld() {
  return groundAnd("block", Eigen::AlignedBox3d(Eigen::Vector3d(2, -4, 0), Eigen::Vector3d(6, 4, 5)));
}

/// The block and a second, lower one at x in [-6, -2], y in [3, 7].
inline sim_world::World smallWorld() {
  using Eigen::AlignedBox3d;
  using Eigen::Vector3d;
  sim_world::TriangleMesh mesh = sim_world::makeBox(AlignedBox3d(Vector3d(-14, -14, -1), Vector3d(14, 14, 0)));
  mesh.append(sim_world::makeBox(AlignedBox3d(Vector3d(2, -4, 0), Vector3d(6, 4, 5))));
  mesh.append(sim_world::makeBox(AlignedBox3d(Vector3d(-6, 3, 0), Vector3d(-2, 7, 3))));
  return sim_world::World::fromMesh("small", mesh, AlignedBox3d(Vector3d(-12, -12, 0), Vector3d(12, 12, 12)),
                                    Vector3d(-9, -9, 0));
}

/// The defaults with a lighter scanner (1 deg beams at 20 Hz) and coarser coverage sampling.
inline config::MissionConfig lightConfig() {
  config::MissionConfig c;
  c.hokuyo.beams = 271;
  c.hokuyo.rate_hz = 20.0;
  c.coverage.samples_per_m2 = 2.0;
  c.coverage.voxel_size = 1.0;
  return c;
}

}  // namespace mission_test
