#include "geometry.hpp"

#include <algorithm>
#include <cmath>

#include "parallel/parallel_for.hpp"

namespace nbv::detail {

float maxDisplacement(const SimulationParams& p) { return p.max_displacement_fraction * p.particle_radius; }

float hashCellSize(const SimulationParams& p) {
  const float need = std::max(2.f * p.particle_radius, p.particle_radius + p.collider_radius);
  return p.hash_cell_size > 0.f ? p.hash_cell_size : need;
}

Geometry makeGeometry(const SimulationParams& p, const Box& box) {
  Geometry g{};
  const float cell = hashCellSize(p);
  const float gain[3] = {p.gain_cell_horizontal, p.gain_cell_horizontal, p.gain_cell_vertical};
  for (int a = 0; a < 3; ++a) {
    const float ext = box.max[a] - box.min[a];
    g.hash.geom.origin[a] = box.min[a];
    g.hash.geom.cell[a] = cell;
    g.hash.geom.dims[a] = std::max(1, static_cast<int>(std::ceil(ext / cell)));
    g.hash.bits[a] = bitsFor(static_cast<std::uint32_t>(g.hash.geom.dims[a] - 1));
    g.gain.origin[a] = box.min[a];
    g.gain.cell[a] = gain[a];
    g.gain.dims[a] = std::max(1, static_cast<int>(std::ceil(ext / gain[a])));
    g.step.lo[a] = box.min[a];
    g.step.hi[a] = box.max[a];
  }
  g.hash.morton = p.cell_order == CellOrder::Morton;
  StepConstants& s = g.step;
  s.dt = p.timestep;
  s.gravity_dv = p.gravity * p.timestep;
  s.damping_factor = std::exp(-p.global_damping * p.timestep);
  s.r = p.particle_radius;
  s.particle_contact = 2.f * p.particle_radius;
  s.collider_contact = p.particle_radius + p.collider_radius;
  s.spring = p.spring;
  s.particle_damping = p.particle_damping;
  s.collider_damping = p.collider_damping;
  s.shear = p.shear;
  s.attraction = p.attraction;
  s.restitution = p.wall_restitution;
  s.max_displacement = maxDisplacement(p);
  s.spawn_speed = p.spawn_speed;
  const auto columns = [&](int a) {
    const float span = box.max[a] - box.min[a] - 2.2f * p.particle_radius;  // jitter stays inside
    return std::max(1u, static_cast<std::uint32_t>(span / (2.02f * p.particle_radius)) + 1u);
  };
  s.lattice_nx = columns(0);
  s.lattice_ny = columns(1);
  s.seed_lo = static_cast<std::uint32_t>(p.seed);
  s.seed_hi = static_cast<std::uint32_t>(p.seed >> 32);
  return g;
}

void sortByCell(const HashGrid& grid, const Float4* points, std::uint32_t n, std::uint32_t threads,
                std::vector<std::uint64_t>& keys, std::vector<std::uint32_t>& start,
                std::vector<std::uint32_t>& stop, std::vector<std::uint32_t>& occupied) {
  keys.resize(n);
  parallel::parallelForChunks(n, int(parallel::workerCount(int(threads), n, 1024)), [&](std::size_t b, std::size_t e) {
    for (std::uint32_t i = b; i < e; ++i) {
      keys[i] = (std::uint64_t(grid.keyOf(points[i].x, points[i].y, points[i].z)) << 32) | i;
    }
  });
  std::sort(keys.begin(), keys.end());
  for (std::uint32_t key : occupied) start[key] = Tables::kEmpty;
  occupied.clear();
  for (std::uint32_t i = 0; i < n; ++i) {
    const auto key = std::uint32_t(keys[i] >> 32);
    if (key == GridGeometry::kOutside) break;
    if (i == 0 || std::uint32_t(keys[i - 1] >> 32) != key) {
      start[key] = i;
      occupied.push_back(key);
    }
    stop[key] = i + 1;
  }
}

}  // namespace nbv::detail
