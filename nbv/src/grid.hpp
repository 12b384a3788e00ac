#pragma once
#include <cstdint>

#include "hd.hpp"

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

/// The spatial hash of particles and colliders: a grid geometry plus the order in which its
/// cells are numbered. A key is the sum of three per-axis keys, so the 27-cell neighbourhood
/// costs 9 axis keys: linear order (x fastest) or Morton (bits interleaved x, y, z, each
/// axis with only the bits its size needs, so the key range stays the padded cell count).
struct HashGrid {
  GridGeometry geom;
  bool morton = false;
  int bits[3] = {0, 0, 0};  ///< bits per axis (Morton)

  /// Keys are in [0, keyCount()); the sort needs only bitsNeeded() bits.
  NBV_HD std::uint32_t keyCount() const {
    if (!morton) return geom.cellCount();
    return 1u << (bits[0] + bits[1] + bits[2]);
  }

  /// Key contribution of coordinate v on axis a (v inside the grid).
  NBV_HD std::uint32_t axisKey(int a, int v) const {
    if (!morton) {
      std::uint32_t stride = 1;
      for (int k = 0; k < a; ++k) stride *= static_cast<std::uint32_t>(geom.dims[k]);
      return static_cast<std::uint32_t>(v) * stride;
    }
    std::uint32_t key = 0;
    int out = 0;
    const int maxBits = bits[0] > bits[1] ? (bits[0] > bits[2] ? bits[0] : bits[2])
                                          : (bits[1] > bits[2] ? bits[1] : bits[2]);
    for (int b = 0; b < maxBits; ++b) {
      for (int k = 0; k < 3; ++k) {
        if (b >= bits[k]) continue;
        if (k == a) key |= ((static_cast<std::uint32_t>(v) >> b) & 1u) << out;
        ++out;
      }
    }
    return key;
  }

  /// Key of a cell, or GridGeometry::kOutside: positions outside are never aliased.
  NBV_HD std::uint32_t key(Cell c) const {
    if (!geom.contains(c)) return GridGeometry::kOutside;
    return axisKey(0, c.x) + axisKey(1, c.y) + axisKey(2, c.z);
  }

  NBV_HD std::uint32_t keyOf(float x, float y, float z) const { return key(geom.cellOf(x, y, z)); }
};

/// Smallest number of bits that holds every value in [0, n].
inline int bitsFor(std::uint32_t n) {
  int b = 0;
  while (b < 32 && (n >> b) != 0u) ++b;
  return b;
}

}  // namespace nbv
