#pragma once
// The flight_plan tests' recorded clouds and small mission: ground planes written as .xyz
// files, and the parameters of tests/mission/data/plan_small.yaml.
#include <filesystem>
#include <fstream>
#include <functional>

#include "config/mission_config.hpp"

namespace plan_fixtures {

/// A ground plane at z = 1 m of (nx + 1) x (ny + 1) points 0.3 m apart from (0, 0), less the
/// points where `hole(x, y)`, as the .xyz file `file` (its folder created).
inline std::filesystem::path writeGround(const std::filesystem::path& file, int nx, int ny,
                                         const std::function<bool(double, double)>& hole) {
  std::filesystem::create_directories(file.parent_path());
  std::ofstream out(file);
  out << "# test ground\n";
  for (int i = 0; i <= nx; ++i) {
    for (int j = 0; j <= ny; ++j) {
      const double x = 0.3 * i, y = 0.3 * j;
      if (!hole(x, y)) out << x << ' ' << y << " 1\n";
    }
  }
  return file;
}

/// The parameters of tests/mission/data/plan_small.yaml: a small CPU simulation.
inline config::MissionConfig smallConfig() {
  config::MissionConfig c;
  c.mission.flight_time_budget_s = 300.0;
  c.mission.reserve_s = 30.0;
  c.mission.min_gain_threshold = 3.0;
  c.mission.takeoff_altitude_m = 5.0;
  c.vehicle.size = {0.3, 0.3, 0.3};
  c.vehicle.safety_margin = 0.2;
  c.flight_export.min_altitude_m = 1.0;
  c.particle.backend = nbv::Backend::Cpu;
  nbv::SimulationParams& s = c.particle.simulation;
  s.particle_count = 400;
  s.max_steps = 1500;
  s.view_lift = 2.5F;
  s.view_lift_max = 4.5F;
  s.view_clearance = 0.5F;
  s.view_standoff = 0.5F;
  s.merge_radius = 1.0F;
  s.min_gain_events = 5;
  s.check_interval = 50;
  return c;
}

}  // namespace plan_fixtures
