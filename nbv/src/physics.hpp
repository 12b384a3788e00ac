#pragma once
// The per-particle physics of one simulation step, written once for both backends (the CPU
// threads and the CUDA kernels call these same functions). Plain float structs only.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "grid.hpp"
#include "hd.hpp"

namespace nbv {

/// 16-byte aligned xyzw, the layout of CUDA's float4 (Table I: P_pos, P_vel, P_col, C_pos).
/// P_pos.w carries the particle id, P_vel.w its respawn count, P_col.w 1 when a contact is
/// stored (xyz = the contact point).
struct alignas(16) Float4 {
  float x, y, z, w;
};

struct Float3 {
  float x, y, z;
};

/// A collider position in binary16 (the paper's outlook: half the bytes of a Float4), stored
/// relative to the centre of b, so |value| <= 0.5 * box edge; the error is at most 2^-11 of it.
struct alignas(8) Half4 {
  std::uint16_t x, y, z, w;
};

/// Round-to-nearest float -> binary16; values below 2^-14 flush to zero (sub-0.1 mm here).
NBV_HD std::uint16_t floatToHalf(float f) {
  std::uint32_t b;
  memcpy(&b, &f, sizeof b);
  const std::uint16_t sign = static_cast<std::uint16_t>((b >> 16) & 0x8000u);
  const int exp = static_cast<int>((b >> 23) & 0xffu) - 127 + 15;
  if (exp <= 0) return sign;
  if (exp >= 31) return static_cast<std::uint16_t>(sign | 0x7bffu);  // clamp to the largest finite
  std::uint32_t h = (static_cast<std::uint32_t>(exp) << 10) | ((b >> 13) & 0x3ffu);
  h += ((b >> 12) & 1u);  // round half up on the dropped bits (carry may bump the exponent)
  return static_cast<std::uint16_t>(sign | (h > 0x7bffu ? 0x7bffu : h));
}

NBV_HD float halfToFloat(std::uint16_t h) {
  const std::uint32_t sign = static_cast<std::uint32_t>(h & 0x8000u) << 16;
  const std::uint32_t exp = (h >> 10) & 0x1fu;
  if (exp == 0) return 0.f;  // only zero is written (see floatToHalf)
  const std::uint32_t b = sign | ((exp + 112u) << 23) | (static_cast<std::uint32_t>(h & 0x3ffu) << 13);
  float f;
  memcpy(&f, &b, sizeof f);
  return f;
}

NBV_HD Float3 operator+(Float3 a, Float3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
NBV_HD Float3 operator-(Float3 a, Float3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
NBV_HD Float3 operator*(float s, Float3 a) { return {s * a.x, s * a.y, s * a.z}; }
NBV_HD float dot(Float3 a, Float3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
NBV_HD Float3 xyz(const Float4& v) { return {v.x, v.y, v.z}; }

/// The binary16 form of a collider, relative to `origin`.
NBV_HD Half4 toHalf(const Float4& c, Float3 origin) {
  return Half4{floatToHalf(c.x - origin.x), floatToHalf(c.y - origin.y), floatToHalf(c.z - origin.z), 0};
}

/// Everything a step needs, derived once from SimulationParams and the box.
struct StepConstants {
  float dt;
  float gravity_dv;        ///< g * dt, m/s
  float damping_factor;    ///< exp(-global_damping * dt)
  float r;                 ///< particle radius
  float particle_contact;  ///< 2r
  float collider_contact;  ///< r + collider radius
  float spring, particle_damping, collider_damping, shear, attraction;
  float restitution;
  float max_displacement;  ///< m per step
  float spawn_speed;
  std::uint32_t lattice_nx, lattice_ny;  ///< initial lattice columns (spacing 2.02 r)
  float lo[3], hi[3];      ///< box b
  std::uint32_t seed_lo, seed_hi;
};

// ---- counter-based randomness: the same numbers on every backend and thread count ----------

NBV_HD std::uint32_t mix32(std::uint32_t h) {
  h ^= h >> 16;
  h *= 0x7feb352dU;
  h ^= h >> 15;
  h *= 0x846ca68bU;
  h ^= h >> 16;
  return h;
}

/// Uniform in [0, 1) from (seed, particle id, respawn count, draw index).
NBV_HD float uniform01(const StepConstants& c, std::uint32_t id, std::uint32_t spawn,
                       std::uint32_t draw) {
  std::uint32_t h = mix32(c.seed_lo ^ 0x9e3779b9U);
  h = mix32(h ^ c.seed_hi);
  h = mix32(h ^ id);
  h = mix32(h ^ (spawn * 0x85ebca6bU));
  h = mix32(h ^ (draw + 0x632be5abU));
  return static_cast<float>(h >> 8) * (1.0f / 16777216.0f);
}

NBV_HD std::uint32_t particleId(const Float4& pos) { return static_cast<std::uint32_t>(pos.w); }
NBV_HD std::uint32_t spawnCount(const Float4& vel) { return static_cast<std::uint32_t>(vel.w); }

/// The free-fall bounds of one column (x, y) of the spatial hash: no collider within
/// free_fall_reach lies above `top` - clearance or below `bottom` + clearance. A column with
/// none near has bottom = +inf: whatever is there has left the cloud.
struct ColumnSpan {
  float top, bottom;
};

/// The column span over (x, y), clamped into the grid.
NBV_HD const ColumnSpan& spanAt(const GridGeometry& g, const ColumnSpan* columns, float x, float y) {
  const Cell cell = g.cellOf(x, y, g.origin[2]);
  const int cx = cell.x < 0 ? 0 : (cell.x >= g.dims[0] ? g.dims[0] - 1 : cell.x);
  const int cy = cell.y < 0 ? 0 : (cell.y >= g.dims[1] ? g.dims[1] - 1 : cell.y);
  return columns[cy * g.dims[0] + cx];
}

/// Where particles are poured over (x, y): b's top layer, or with column spans (skip_free_fall)
/// just above the colliders near the column, so no step is spent falling through empty space.
NBV_HD float pourHeight(const StepConstants& c, const GridGeometry& g, const ColumnSpan* columns, float x, float y) {
  const float top = c.hi[2] - c.r;
  if (!columns) return top;
  const float span_top = spanAt(g, columns, x, y).top;
  return span_top < top ? span_top : top;
}

/// A fresh position in the pour layer (2r thick, under pourHeight) and a fresh random
/// velocity; the stored contact is cleared. `spawn` numbers the respawn: 0 is the initial
/// placement, a jittered lattice at 2.02 r spacing (no initial overlaps) filling b from the
/// top down, or with column spans stacked up from each column's pour height; particles the
/// lattice cannot hold go to the pour layer at random.
NBV_HD void spawnParticle(const StepConstants& c, const GridGeometry& g, const ColumnSpan* columns,
                          std::uint32_t id, std::uint32_t spawn, Float4& pos, Float4& vel, Float4& col) {
  const float r = c.r;
  const float u0 = uniform01(c, id, spawn, 0), u1 = uniform01(c, id, spawn, 1);
  const float u2 = uniform01(c, id, spawn, 2);
  const std::uint32_t per_layer = c.lattice_nx * c.lattice_ny;
  const float layer = static_cast<float>(id / per_layer) * 2.02f * r;
  bool placed = false;
  if (spawn == 0) {
    const std::uint32_t k = id % per_layer;
    const float jitter = 0.1f * r;
    pos.x = c.lo[0] + r + static_cast<float>(k % c.lattice_nx) * 2.02f * r + jitter * u0;
    pos.y = c.lo[1] + r + static_cast<float>(k / c.lattice_nx) * 2.02f * r + jitter * u1;
    const float top = c.hi[2] - r;
    pos.z = (columns ? pourHeight(c, g, columns, pos.x, pos.y) + layer : top - layer) - jitter * u2;
    placed = columns ? pos.z <= top : pos.z > c.lo[2] + 2.f * r - jitter * u2;
  }
  if (!placed) {
    pos.x = c.lo[0] + r + u0 * (c.hi[0] - c.lo[0] - 2.f * r);
    pos.y = c.lo[1] + r + u1 * (c.hi[1] - c.lo[1] - 2.f * r);
    pos.z = pourHeight(c, g, columns, pos.x, pos.y) - u2 * 2.f * r;
  }
  pos.w = static_cast<float>(id);
  const float v0 = uniform01(c, id, spawn, 3) * 2.f - 1.f;
  const float v1 = uniform01(c, id, spawn, 4) * 2.f - 1.f;
  const float v2 = uniform01(c, id, spawn, 5);
  vel.x = c.spawn_speed * v0;
  vel.y = c.spawn_speed * v1;
  vel.z = -c.spawn_speed * v2;
  vel.w = static_cast<float>(spawn);
  col = Float4{0.f, 0.f, 0.f, 0.f};
}

/// When the colliders change, a particle of the initial placement that has touched nothing
/// yet is placed again over the new cloud (it is still falling through empty space).
NBV_HD bool pourAgainIfFresh(const StepConstants& c, const GridGeometry& g, const ColumnSpan* columns,
                             Float4& pos, Float4& vel, Float4& col) {
  if (spawnCount(vel) != 0 || col.w > 0.f) return false;
  spawnParticle(c, g, columns, particleId(pos), 0, pos, vel, col);
  return true;
}

// ---- DEM contact ---------------------------------------------------------------------------

/// Acceleration on a body at `self` from one contact with `other` (relVel = v_other - v_self),
/// zero beyond the contact distance. Spring, damping, shear and attraction are per unit
/// mass, so the caller scales by dt. Equal and opposite for the two bodies of a contact.
NBV_HD Float3 demAcceleration(Float3 relPos, Float3 relVel, float contact, float spring,
                              float damping, float shear, float attraction) {
  const float d2 = dot(relPos, relPos);
  if (d2 >= contact * contact || d2 <= 1e-12f) return {0.f, 0.f, 0.f};
  const float dist = sqrtf(d2);
  const Float3 n = (1.f / dist) * relPos;
  const float vn = dot(relVel, n);
  const Float3 tangential = relVel - vn * n;
  return (spring * (dist - contact)) * n + damping * relVel + shear * tangential +
         attraction * relPos;
}

/// The deepest collider contact of this step (its contact point goes to P_col).
struct ContactTracker {
  float best = 1e30f;
  Float3 point{0.f, 0.f, 0.f};
  NBV_HD void offer(Float3 self, Float3 relPos, float contact, float r) {
    const float d2 = dot(relPos, relPos);
    if (d2 >= contact * contact || d2 >= best) return;
    best = d2;
    const float dist = sqrtf(d2);
    const float reach = dist < r ? dist : r;  // the particle's surface toward the collider
    point = self + (dist > 0.f ? reach / dist : 0.f) * relPos;
  }
};

/// Read-only views of the sorted tables (Table I) for the collide stage. Collider positions
/// are C_pos sorted by cell; CellStart holds kEmpty for an empty cell, CellStop is one past.
struct Tables {
  static constexpr std::uint32_t kEmpty = 0xffffffffu;
  HashGrid grid;
  const Float4* pos;    ///< sorted particle positions
  const Float4* vel;    ///< sorted particle velocities
  const std::uint32_t* p_start;
  const std::uint32_t* p_stop;
  const Float4* colliders;  ///< float positions, or
  const Half4* colliders_half;  ///< binary16 positions relative to half_origin (when set)
  Float3 half_origin;
  const std::uint32_t* c_start;
  const std::uint32_t* c_stop;
  const ColumnSpan* columns;  ///< per hash column, x fastest; nullptr: skip_free_fall off
  /// Cell lists instead of sorted ranges (the GPU path for small particle counts): cell key
  /// k holds min(p_count[k], cell_list_capacity) particle indices at p_list[k * capacity].
  /// nullptr: particles are found through p_start/p_stop in sorted order.
  const std::uint32_t* p_list;
  const std::uint32_t* p_count;
  std::uint32_t cell_list_capacity;
};

/// Fixed slots per cell of the cell lists. A cell's edge is >= 2r, so particles whose
/// overlap stays under 13 % of 2r cannot crowd more than 8 centres into it (one per octant).
constexpr std::uint32_t kCellListCapacity = 8;

/// The sorted entries of the cells with keys [k0, k1]: contiguous, because the keys are
/// consecutive (a row of x-neighbours in linear order, or a single cell).
NBV_HD void keyRange(const std::uint32_t* start, const std::uint32_t* stop, std::uint32_t k0,
                     std::uint32_t k1, std::uint32_t& b, std::uint32_t& e) {
  b = Tables::kEmpty;
  e = 0;
  for (std::uint32_t k = k0; k <= k1; ++k) {
    const std::uint32_t s = start[k];
    if (s == Tables::kEmpty) continue;
    if (b == Tables::kEmpty) b = s;
    e = stop[k];
  }
}

/// Contacts of particle i (at p, moving at v) with the colliders and the particles of the
/// cells keyed k0..k1 (one cell, or a run of x-neighbours in linear order): accelerations
/// added to `acc`, the deepest collider contact offered to `contact`.
NBV_HD void touchCells(const Tables& t, std::uint32_t i, Float3 p, Float3 v, const StepConstants& c,
                       std::uint32_t k0, std::uint32_t k1, Float3& acc, ContactTracker& contact) {
  const Float3 minus_v{-v.x, -v.y, -v.z};
  std::uint32_t b, e;
  keyRange(t.c_start, t.c_stop, k0, k1, b, e);
  for (std::uint32_t j = b; b != Tables::kEmpty && j < e; ++j) {
    const Float3 q = t.colliders_half
                         ? t.half_origin + Float3{halfToFloat(t.colliders_half[j].x), halfToFloat(t.colliders_half[j].y),
                                                  halfToFloat(t.colliders_half[j].z)}
                         : xyz(t.colliders[j]);
    const Float3 rel = q - p;
    acc = acc + demAcceleration(rel, minus_v, c.collider_contact, c.spring, c.collider_damping, c.shear,
                                c.attraction);
    contact.offer(p, rel, c.collider_contact, c.r);
  }
  const auto touch = [&](std::uint32_t j) {
    if (j == i) return;
    acc = acc + demAcceleration(xyz(t.pos[j]) - p, xyz(t.vel[j]) - v, c.particle_contact, c.spring,
                                c.particle_damping, c.shear, c.attraction);
  };
  if (t.p_list) {
    for (std::uint32_t k = k0; k <= k1; ++k) {
      const std::uint32_t count = t.p_count[k] < t.cell_list_capacity ? t.p_count[k] : t.cell_list_capacity;
      for (std::uint32_t s = 0; s < count; ++s) touch(t.p_list[std::size_t(k) * t.cell_list_capacity + s]);
    }
    return;
  }
  keyRange(t.p_start, t.p_stop, k0, k1, b, e);
  for (std::uint32_t j = b; b != Tables::kEmpty && j < e; ++j) touch(j);
}

/// A particle's 27 neighbour cells as units of work that lanes sharing the particle split:
/// the 27 cells alone in Morton order or where there is a lane for each (lanes >= 27), else
/// the 9 rows of three x-neighbours (in linear order each row is one contiguous key range, so
/// 9 range look-ups per table instead of 27).
NBV_HD bool singleCellUnits(const HashGrid& h, int lanes) { return h.morton || lanes >= 27; }

/// The keys k0..k1 of unit u (dz slowest, then dy, then dx) of `cell`'s neighbourhood;
/// false where the unit lies outside the grid.
NBV_HD bool neighbourUnit(const HashGrid& h, bool single_cells, Cell cell, int u, std::uint32_t& k0,
                          std::uint32_t& k1) {
  const GridGeometry& g = h.geom;
  const int row = single_cells ? u / 3 : u;
  const int y = cell.y + row % 3 - 1, z = cell.z + row / 3 - 1;
  if (y < 0 || z < 0 || y >= g.dims[1] || z >= g.dims[2]) return false;
  int x0 = cell.x - 1, x1 = cell.x + 1;
  if (single_cells) x0 = x1 = cell.x + u % 3 - 1;
  if (x0 < 0) x0 = 0;
  if (x1 >= g.dims[0]) x1 = g.dims[0] - 1;
  if (x0 > x1) return false;
  const std::uint32_t kyz = h.axisKey(2, z) + h.axisKey(1, y);
  k0 = kyz + h.axisKey(0, x0);
  k1 = kyz + h.axisKey(0, x1);
  return true;
}

/// Contacts of particle i with the neighbour units lane, lane + lanes, ... (one lane: all of
/// them): accelerations (per unit mass, not yet scaled by dt) and the deepest collider contact.
NBV_HD Float3 touchNeighbours(const Tables& t, std::uint32_t i, const StepConstants& c, int lane, int lanes,
                              ContactTracker& contact) {
  const Float3 p = xyz(t.pos[i]), v = xyz(t.vel[i]);
  const Cell cell = t.grid.geom.cellOf(p.x, p.y, p.z);
  Float3 acc{0.f, 0.f, 0.f};
  std::uint32_t k0, k1;
  const bool single = singleCellUnits(t.grid, lanes);
  for (int u = lane; u < (single ? 27 : 9); u += lanes) {
    if (neighbourUnit(t.grid, single, cell, u, k0, k1)) touchCells(t, i, p, v, c, k0, k1, acc, contact);
  }
  return acc;
}

/// Velocity change of particle i from all contacts in its 27 cells; records the deepest
/// collider contact in `contact`.
NBV_HD Float3 collide(const Tables& t, std::uint32_t i, const StepConstants& c,
                      ContactTracker& contact) {
  return c.dt * touchNeighbours(t, i, c, 0, 1, contact);
}

/// Gravity, global damping, the displacement cap, box walls (sides and top) with
/// restitution; returns true when the particle reached b's floor.
NBV_HD bool integrate(const StepConstants& c, Float3 dv, Float4& pos, Float4& vel) {
  Float3 v = xyz(vel) + dv;
  v.z -= c.gravity_dv;
  v = c.damping_factor * v;
  const float step2 = dot(v, v) * c.dt * c.dt;
  if (step2 > c.max_displacement * c.max_displacement) {
    v = (c.max_displacement / (sqrtf(step2))) * v;  // no tunnelling through the colliders
  }
  float p[3] = {pos.x + v.x * c.dt, pos.y + v.y * c.dt, pos.z + v.z * c.dt};
  float vv[3] = {v.x, v.y, v.z};
  for (int a = 0; a < 3; ++a) {
    if (a < 2 && p[a] < c.lo[a] + c.r) {
      p[a] = c.lo[a] + c.r;
      if (vv[a] < 0.f) vv[a] = -c.restitution * vv[a];
    }
    if (p[a] > c.hi[a] - c.r) {
      p[a] = c.hi[a] - c.r;
      if (vv[a] > 0.f) vv[a] = -c.restitution * vv[a];
    }
  }
  pos.x = p[0];
  pos.y = p[1];
  pos.z = p[2];
  vel.x = vv[0];
  vel.y = vv[1];
  vel.z = vv[2];
  return p[2] < c.lo[2] + c.r;
}

/// With column spans, a particle below its column's span has passed the cloud: nothing is
/// left to touch on its way down, so it counts as reaching the floor now.
NBV_HD bool passedTheCloud(const Tables& t, const Float4& pos) {
  return t.columns && pos.z < spanAt(t.grid.geom, t.columns, pos.x, pos.y).bottom;
}

/// What a floor hit contributes to G_IG: the cell of the last contact point and the point.
struct FloorHit {
  bool counted = false;  ///< false: the particle fell without touching a collider
  Float3 point{0.f, 0.f, 0.f};
};

/// The rest of particle i's step once its contacts are summed (dv, the deepest contact):
/// integrate, floor test, respawn.
NBV_HD FloorHit finishStep(const Tables& t, const Float4* col_in, std::uint32_t i, const StepConstants& c,
                           Float3 dv, const ContactTracker& contact, Float4& pos_out, Float4& vel_out,
                           Float4& col_out) {
  Float4 pos = t.pos[i], vel = t.vel[i], col = col_in[i];
  if (contact.best < 1e30f) col = Float4{contact.point.x, contact.point.y, contact.point.z, 1.f};
  FloorHit hit;
  if (integrate(c, dv, pos, vel) || passedTheCloud(t, pos)) {
    hit.counted = col.w > 0.f;
    hit.point = xyz(col);
    spawnParticle(c, t.grid.geom, t.columns, particleId(pos), spawnCount(vel) + 1, pos, vel, col);
  }
  pos_out = pos;
  vel_out = vel;
  col_out = col;
  return hit;
}

/// One whole step of particle i: collide, integrate, floor test, respawn. Writes the new
/// state to (pos_out, vel_out, col_out) and returns the gain event, which the backend adds
/// to G_IG (atomically on the GPU).
NBV_HD FloorHit stepParticle(const Tables& t, const Float4* col_in, std::uint32_t i,
                             const StepConstants& c, Float4& pos_out, Float4& vel_out,
                             Float4& col_out) {
  ContactTracker contact;
  const Float3 dv = collide(t, i, c, contact);
  return finishStep(t, col_in, i, c, dv, contact, pos_out, vel_out, col_out);
}

}  // namespace nbv
