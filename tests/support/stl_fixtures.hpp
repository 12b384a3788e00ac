#pragma once
// World files as users bring them, written by the tests: ASCII STL in a file frame of their
// own (Y-up, other units), single-sided walls without a floor.
#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <vector>

#include "sim_world/mesh.hpp"

namespace nbv_test {

/// One wall of zero thickness: a vertical rectangle over the segment (x0, y0)-(x1, y1), from
/// z = 0 to `height`, as two triangles facing one way only.
inline void addSingleSidedWall(sim_world::TriangleMesh& m, double x0, double y0, double x1, double y1, double height) {
  const int o = static_cast<int>(m.vertices.size());
  m.vertices.insert(m.vertices.end(), {Eigen::Vector3d(x0, y0, 0), Eigen::Vector3d(x1, y1, 0),
                                       Eigen::Vector3d(x1, y1, height), Eigen::Vector3d(x0, y0, height)});
  m.triangles.emplace_back(o, o + 1, o + 2);
  m.triangles.emplace_back(o, o + 2, o + 3);
}

/// A 12 x 9 m maze of single-sided walls 2.5 m tall, no floor, no ceiling, z up: the outer
/// rectangle and three inner walls that make one serpentine corridor 3 m wide from the
/// (0, 0) corner to the (12, 0) corner.
inline sim_world::TriangleMesh serpentineMaze() {
  constexpr double kH = 2.5;
  sim_world::TriangleMesh m;
  addSingleSidedWall(m, 0, 0, 12, 0, kH);
  addSingleSidedWall(m, 12, 0, 12, 9, kH);
  addSingleSidedWall(m, 12, 9, 0, 9, kH);
  addSingleSidedWall(m, 0, 9, 0, 0, kH);
  addSingleSidedWall(m, 3, 0, 3, 6, kH);
  addSingleSidedWall(m, 6, 9, 6, 3, kH);
  addSingleSidedWall(m, 9, 0, 9, 6, kH);
  return m;
}

/// `mesh` (metres, z up) written as ASCII STL in a Y-up frame (file x, y, z = x, z, -y) of
/// `units_per_metre`, as modelling tools export it.
inline void writeYUpStl(const sim_world::TriangleMesh& mesh, const std::filesystem::path& file,
                        double units_per_metre = 1.0) {
  std::ofstream out(file);
  out.precision(9);
  const auto put = [&](const Eigen::Vector3d& v) {
    out << "vertex " << units_per_metre * v.x() << ' ' << units_per_metre * v.z() << ' ' << -units_per_metre * v.y()
        << '\n';
  };
  out << "solid maze\n";
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const Eigen::Vector3d n = mesh.normal(i).normalized();
    out << "facet normal " << n.x() << ' ' << n.z() << ' ' << -n.y() << "\nouter loop\n";
    for (int k = 0; k < 3; ++k) put(mesh.vertices[mesh.triangles[i][k]]);
    out << "endloop\nendfacet\n";
  }
  out << "endsolid maze\n";
}

}  // namespace nbv_test
