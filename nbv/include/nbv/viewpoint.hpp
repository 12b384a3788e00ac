#pragma once
#include <Eigen/Core>

namespace nbv {

/// One next best view, as ranked by the particle simulation (DESIGN.md, `nbvs.json`).
struct Viewpoint {
  int rank = 0;                   ///< 1 = most gain
  double gain = 0.0;              ///< particles that passed through this gap
  double normalized_gain = 0.0;   ///< gain / gain of rank 1, in (0, 1]
  Eigen::Vector3f gap = Eigen::Vector3f::Zero();            ///< mean contact position, m
  Eigen::Vector3f view_position = Eigen::Vector3f::Zero();  ///< free position to scan from, m
  float yaw = 0.0f;               ///< heading facing the gap, rad (ENU, from +x)
};

}  // namespace nbv
