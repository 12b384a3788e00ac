#pragma once
#include <Eigen/Core>
#include <sstream>
#include <string>

namespace sim_world {

/// "(x, y, z)" with up to 6 significant digits: a position in a message.
inline std::string describe(const Eigen::Vector3d& p) {
  std::ostringstream s;
  s << '(' << p.x() << ", " << p.y() << ", " << p.z() << ')';
  return s.str();
}

}  // namespace sim_world
