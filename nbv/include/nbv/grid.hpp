#pragma once
#include <cstdint>

#include "nbv/hd.hpp"

namespace nbv {

/// Integer cell coordinate of a uniform grid.
struct Cell {
  int x, y, z;
};

/// A uniform grid over the bounding box: the spatial hash of particles and colliders and the
/// information-gain grid share this geometry type. Positions outside the grid map to
/// `kOutside`, never to a wrapped cell (the original code aliased them with `%`).
struct GridGeometry {
  static constexpr std::uint32_t kOutside = 0xffffffffu;

  float origin[3];  ///< minimum corner, m
  float cell[3];    ///< cell edge length per axis, m
  int dims[3];      ///< cells per axis

  NBV_HD std::uint32_t cellCount() const {
    return static_cast<std::uint32_t>(dims[0]) * dims[1] * dims[2];
  }

  /// Cell containing (x, y, z); coordinates may lie outside the grid.
  NBV_HD Cell cellOf(float x, float y, float z) const {
    return Cell{floorToInt((x - origin[0]) / cell[0]), floorToInt((y - origin[1]) / cell[1]),
                floorToInt((z - origin[2]) / cell[2])};
  }

  NBV_HD bool contains(Cell c) const {
    return c.x >= 0 && c.y >= 0 && c.z >= 0 && c.x < dims[0] && c.y < dims[1] && c.z < dims[2];
  }

  /// Linear (x fastest) index of a cell, or kOutside.
  NBV_HD std::uint32_t linearIndex(Cell c) const {
    if (!contains(c)) return kOutside;
    return (static_cast<std::uint32_t>(c.z) * dims[1] + c.y) * dims[0] + c.x;
  }

 private:
  NBV_HD static int floorToInt(float v) {
    const int i = static_cast<int>(v);
    return (v < static_cast<float>(i)) ? i - 1 : i;
  }
};

}  // namespace nbv
