#include "tiling.hpp"

#include <algorithm>
#include <cmath>

namespace nbv::detail {

bool isTiled(const SimulationParams& p, const Box& box) {
  if (!(p.tile_size > 0.f)) return false;
  const float whole = p.tile_size + 2.f * p.tile_overlap;
  return box.max.x() - box.min.x() > whole || box.max.y() - box.min.y() > whole;
}

std::vector<TileBox> tileLayout(const SimulationParams& p, const Box& box) {
  if (!isTiled(p, box)) return {};
  const float g = p.gain_cell_horizontal;
  const int overlap = static_cast<int>(std::ceil(p.tile_overlap / g));
  int cells[2], count[2], per[2];
  for (int a = 0; a < 2; ++a) {
    cells[a] = std::max(1, static_cast<int>(std::ceil((box.max[a] - box.min[a]) / g)));
    count[a] = std::max(1, static_cast<int>(std::ceil(cells[a] * g / p.tile_size)));
    per[a] = (cells[a] + count[a] - 1) / count[a];
    count[a] = (cells[a] + per[a] - 1) / per[a];  // no empty tile at the end
  }
  std::vector<TileBox> tiles;
  for (int j = 0; j < count[1]; ++j) {
    for (int i = 0; i < count[0]; ++i) {
      TileBox t{};
      const int k[2] = {i, j};
      for (int a = 0; a < 2; ++a) {
        t.core_lo[a] = k[a] * per[a];
        t.core_hi[a] = std::min(cells[a], t.core_lo[a] + per[a]);
        t.box_lo[a] = std::max(0, t.core_lo[a] - overlap);
        t.box_hi[a] = std::min(cells[a], t.core_hi[a] + overlap);
        t.box.min[a] = box.min[a] + static_cast<float>(t.box_lo[a]) * g;
        t.box.max[a] = t.box_hi[a] == cells[a] ? box.max[a] : box.min[a] + static_cast<float>(t.box_hi[a]) * g;
      }
      t.box.min.z() = box.min.z();
      t.box.max.z() = box.max.z();
      tiles.push_back(t);
    }
  }
  return tiles;
}

SimulationParams tileParams(const SimulationParams& p, const TileBox& tile, std::uint32_t index,
                            std::uint32_t threads) {
  SimulationParams t = p;
  const double area = double(tile.box.max.x() - tile.box.min.x()) * double(tile.box.max.y() - tile.box.min.y());
  const double count = std::round(double(p.particle_count) * area / (double(p.tile_size) * p.tile_size));
  t.particle_count = static_cast<std::uint32_t>(std::clamp(count, 1.0, double(1u << 24)));
  t.seed = p.seed + 0x9e3779b97f4a7c15ull * (index + 1);
  t.tile_size = 0.f;
  t.count_open_edges = true;  // a tile's side is no edge of the cloud: b's footprint decides (TiledGenerator)
  t.cpu_threads = threads;
  return t;
}

}  // namespace nbv::detail
