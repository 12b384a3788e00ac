#pragma once
// Private: the parts every procedural scene is drawn with (procedural.cpp, procedural_town.cpp,
// indoor_scenes.cpp, fuel_scenes.cpp).
#include <Eigen/Geometry>
#include <random>

namespace sim_world {

/// The box with corners (x0, y0, z0) and (x1, y1, z1), m.
inline Eigen::AlignedBox3d box(double x0, double y0, double z0, double x1, double y1, double z1) {
  return Eigen::AlignedBox3d(Eigen::Vector3d(x0, y0, z0), Eigen::Vector3d(x1, y1, z1));
}

/// A box of a block's local layout (about the block's centre), turned by quarter turns about
/// the block centre `centre`.
inline Eigen::AlignedBox3d placeInBlock(const Eigen::AlignedBox3d& local, const Eigen::Vector2d& centre,
                                        int quarter_turns) {
  Eigen::AlignedBox3d out;
  for (const Eigen::Vector3d& c : {local.min(), local.max()}) {
    Eigen::Vector2d p(c.x(), c.y());
    for (int k = 0; k < quarter_turns; ++k) p = Eigen::Vector2d(-p.y(), p.x());
    out.extend(Eigen::Vector3d(centre.x() + p.x(), centre.y() + p.y(), c.z()));
  }
  return out;
}

/// A scene's seeded random source: every size and place of a scene is one of these draws, in
/// the order the scene makes them.
class SeededDraws {
 public:
  explicit SeededDraws(unsigned seed) : rng_(seed) {}
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  int uniformInt(int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng_); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
  std::mt19937& rng() { return rng_; }

 private:
  std::mt19937 rng_;
};

}  // namespace sim_world
