#include "nbv/params.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "geometry.hpp"

namespace nbv {

namespace {

[[noreturn]] void badField(const char* field, double value, const char* rule) {
  std::ostringstream msg;
  msg << "nbv::SimulationParams." << field << " = " << value << ": " << rule;
  throw std::invalid_argument(msg.str());
}

void requirePositive(const char* field, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) badField(field, value, "must be a finite number > 0");
}

void requireNonNegative(const char* field, double value) {
  if (!(value >= 0.0) || !std::isfinite(value)) badField(field, value, "must be a finite number >= 0");
}

}  // namespace

using detail::hashCellSize;
using detail::maxDisplacement;

float colliderMinDistance(const SimulationParams& p) {
  if (p.collider_min_distance > 0.f) return p.collider_min_distance;
  return 2.f * p.particle_radius - 2.f * maxDisplacement(p);
}

std::uint32_t fallSteps(float drop, const SimulationParams& p) {
  // As the step integrates: gravity, then the damping, then the displacement cap.
  const float dv = p.gravity * p.timestep, damping = std::exp(-p.global_damping * p.timestep);
  const float cap = maxDisplacement(p);
  float v = 0.f, fallen = 0.f;
  std::uint32_t steps = 0;
  while (fallen < drop && steps < p.max_steps) {
    v = damping * (v + dv);
    fallen += std::min(v * p.timestep, cap);
    ++steps;
  }
  return steps;
}

void validate(const SimulationParams& p, const Box& box) {
  for (int a = 0; a < 3; ++a) {
    if (!box.min.allFinite() || !box.max.allFinite() || !(box.max[a] > box.min[a])) {
      std::ostringstream msg;
      msg << "nbv::Box: max must exceed min on every axis (axis " << "xyz"[a] << ": min "
          << box.min[a] << ", max " << box.max[a] << ")";
      throw std::invalid_argument(msg.str());
    }
  }
  requirePositive("particle_radius", p.particle_radius);
  if (p.particle_count == 0) badField("particle_count", 0, "must be > 0");
  if (p.particle_count > (1u << 24)) badField("particle_count", p.particle_count, "must be <= 2^24 (ids are stored in a float)");
  requireNonNegative("spawn_speed", p.spawn_speed);
  requireNonNegative("collider_radius", p.collider_radius);
  requireNonNegative("collider_min_distance", p.collider_min_distance);
  requirePositive("spring", p.spring);
  requireNonNegative("particle_damping", p.particle_damping);
  requireNonNegative("collider_damping", p.collider_damping);
  requireNonNegative("shear", p.shear);
  requireNonNegative("attraction", p.attraction);
  requirePositive("timestep", p.timestep);
  requireNonNegative("gravity", p.gravity);
  requireNonNegative("global_damping", p.global_damping);
  if (!(p.wall_restitution >= 0.f && p.wall_restitution <= 1.f)) badField("wall_restitution", p.wall_restitution, "must be in [0, 1]");
  if (!(p.max_displacement_fraction > 0.f && p.max_displacement_fraction < 1.f)) {
    badField("max_displacement_fraction", p.max_displacement_fraction, "must be in (0, 1)");
  }
  // Explicit integration of the contact spring is stable only for sqrt(k)*dt well below 2.
  if (std::sqrt(p.spring) * p.timestep > 1.f) {
    badField("spring", p.spring, "too stiff for the timestep: sqrt(spring) * timestep must be <= 1");
  }
  const float d = colliderMinDistance(p);
  if (!(d > 0.f) || d >= 2.f * p.particle_radius) {
    badField("collider_min_distance", d, "must be in (0, 2 * particle_radius): wider spacing lets particles through");
  }
  requireNonNegative("free_fall_clearance", p.free_fall_clearance);
  if (p.skip_free_fall && p.free_fall_clearance < 4.f * p.particle_radius) {
    badField("free_fall_clearance", p.free_fall_clearance, "must be >= 4 * particle_radius: the pour layer (2r thick) would start in contact");
  }
  requireNonNegative("free_fall_reach", p.free_fall_reach);
  requireNonNegative("hash_cell_size", p.hash_cell_size);
  const float need = std::max(2.f * p.particle_radius, p.particle_radius + p.collider_radius);
  if (p.hash_cell_size > 0.f && p.hash_cell_size < need) {
    badField("hash_cell_size", p.hash_cell_size, "must be >= the contact distance (2 * particle_radius and particle_radius + collider_radius), else contacts are missed");
  }
  if (p.lanes_per_particle > 32 || (p.lanes_per_particle & (p.lanes_per_particle - 1)) != 0) {
    badField("lanes_per_particle", p.lanes_per_particle, "must be 0 (automatic) or 1, 2, 4, 8, 16 or 32");
  }
  requirePositive("gain_cell_horizontal", p.gain_cell_horizontal);
  requirePositive("gain_cell_vertical", p.gain_cell_vertical);
  if (p.max_steps == 0) badField("max_steps", 0, "must be > 0");
  if (!(p.fall_steps_factor >= 0.f)) badField("fall_steps_factor", p.fall_steps_factor, "must be >= 0");
  if (p.min_fall_steps == 0) badField("min_fall_steps", 0, "must be > 0");
  requireNonNegative("max_time_ms", p.max_time_ms);
  if (p.check_interval == 0) badField("check_interval", 0, "must be > 0");
  requireNonNegative("convergence_tolerance", p.convergence_tolerance);
  if (p.stable_checks == 0) badField("stable_checks", 0, "must be > 0");
  if (p.max_viewpoints == 0) badField("max_viewpoints", 0, "must be > 0");
  if (p.candidate_cells == 0) badField("candidate_cells", 0, "must be > 0");
  requireNonNegative("merge_radius", p.merge_radius);
  requireNonNegative("view_lift", p.view_lift);
  if (!(p.view_lift_max >= p.view_lift)) badField("view_lift_max", p.view_lift_max, "must be >= view_lift");
  requireNonNegative("view_standoff", p.view_standoff);
  requireNonNegative("view_clearance", p.view_clearance);
  requireNonNegative("tile_size", p.tile_size);
  requireNonNegative("tile_overlap", p.tile_overlap);
  if (p.tile_size > 0.f && !(p.tile_overlap < p.tile_size / 2)) {
    badField("tile_overlap", p.tile_overlap, "must be less than half of tile_size");
  }
  // Grid sizes: the keys must fit 32 bits (and the tables memory).
  const Eigen::Vector3f ext = box.max - box.min;
  const double cells = std::ceil(ext.x() / hashCellSize(p)) * std::ceil(ext.y() / hashCellSize(p)) *
                       std::ceil(ext.z() / hashCellSize(p));
  if (cells > double(1u << 30)) badField("hash_cell_size", hashCellSize(p), "gives more than 2^30 spatial-hash cells for the box");
  if (p.cell_order == CellOrder::Morton) {
    // Morton keys pad every axis to a power of two (HashGrid::keyCount): up to 8x the cells.
    double keys = 1.0;
    for (int a = 0; a < 3; ++a) keys *= std::exp2(std::ceil(std::log2(std::max(1.0, double(std::ceil(ext[a] / hashCellSize(p)))))));
    if (keys > double(1u << 30)) {
      badField("hash_cell_size", hashCellSize(p), "with cell_order morton (each axis padded to a power of two) gives more than 2^30 spatial-hash keys for the box");
    }
  }
  const double gain = std::ceil(ext.x() / p.gain_cell_horizontal) * std::ceil(ext.y() / p.gain_cell_horizontal) *
                      std::ceil(ext.z() / p.gain_cell_vertical);
  if (gain > double(1u << 30)) badField("gain_cell_horizontal", p.gain_cell_horizontal, "gives more than 2^30 gain cells for the box");
}

}  // namespace nbv
