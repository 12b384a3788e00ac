// FUEL's viewpoints (frontier_finder.cpp, perception_utils.cpp) and costs (graph_node.cpp,
// fast_exploration_manager.cpp's refineLocalTour), on our map and the mission's sensor.
#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <unordered_map>

#include "mission/fuel.hpp"

namespace mission {

namespace {

Eigen::Matrix3d yawRotation(double yaw) { return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

double bearing(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  return std::atan2(to.y() - from.y(), to.x() - from.x());
}

constexpr double kDeg = M_PI / 180.0;

}  // namespace

SensorView SensorView::frustum(double hfov_deg, double vfov_deg, double range_m, const sim_world::MountPose& mount) {
  SensorView v;
  v.frustum_ = true;
  v.tan_half_h_ = std::tan(hfov_deg * kDeg / 2);
  v.tan_half_v_ = std::tan(vfov_deg * kDeg / 2);
  v.mount_to_body_ = (Eigen::AngleAxisd(mount.yaw, Eigen::Vector3d::UnitZ()) *
                      Eigen::AngleAxisd(mount.pitch, Eigen::Vector3d::UnitY()) *
                      Eigen::AngleAxisd(mount.roll, Eigen::Vector3d::UnitX()))
                         .toRotationMatrix();
  v.mount_offset_ = Eigen::Vector3d(mount.x, mount.y, mount.z);
  v.range_m_ = range_m;
  return v;
}

SensorView SensorView::band(double min_elevation_deg, double max_elevation_deg, double range_m, double sweep_deg) {
  SensorView v;
  v.frustum_ = false;
  v.min_elevation_ = min_elevation_deg * kDeg;
  v.max_elevation_ = max_elevation_deg * kDeg;
  v.range_m_ = range_m;
  v.sweep_deg_ = sweep_deg;
  return v;
}

SensorView SensorView::of(const MissionConfig& c) {
  const auto fused = [&](double sensor_range) {
    return c.map.max_range > 0.0 ? std::min(sensor_range, c.map.max_range) : sensor_range;
  };
  switch (c.mission.sensor) {
    case SensorKind::DepthCamera:
      return frustum(c.camera.hfov_deg, c.camera.vfov_deg, fused(c.camera.max_range), c.camera.mount);
    case SensorKind::Lidar3D:
      return band(c.lidar.elevation_min_deg, c.lidar.elevation_max_deg, fused(c.lidar.max_range), 0.0);
    case SensorKind::Hokuyo2D: {
      // The fan's middle beam points down: its edges rise fov / 2 - 90 deg above the horizontal.
      // Fixed (or nodding) it sweeps round only when the vehicle turns: half a turn does it.
      const bool rotating = c.hokuyo.motion == sim_world::Hokuyo2DParams::Motion::Rotating;
      return band(-90.0, c.hokuyo.fov_deg / 2 - 90.0, fused(c.hokuyo.max_range), rotating ? 0.0 : 180.0);
    }
  }
  throw std::invalid_argument("SensorView: unknown sensor kind");
}

bool SensorView::sees(const Eigen::Vector3d& position, double yaw, const Eigen::Vector3d& point) const {
  const Eigen::Matrix3d body_to_world = yawRotation(yaw);
  const Eigen::Vector3d d = point - (position + body_to_world * mount_offset_);
  const double distance = d.norm();
  if (distance > range_m_) return false;
  if (!frustum_) {
    const double elevation = std::atan2(d.z(), d.head<2>().norm());
    return elevation >= min_elevation_ && elevation <= max_elevation_;
  }
  const Eigen::Vector3d s = mount_to_body_.transpose() * (body_to_world.transpose() * d);
  return s.x() > 0.0 && std::abs(s.y()) <= s.x() * tan_half_h_ && std::abs(s.z()) <= s.x() * tan_half_v_;
}

int countVisibleCells(const Eigen::Vector3d& position, double yaw, const std::vector<Eigen::Vector3d>& cells,
                      const SensorView& view, const mapping::FrontierTracker& tracker) {
  int visible = 0;
  for (const Eigen::Vector3d& cell : cells)
    if (view.sees(position, yaw, cell) && tracker.clearLine(cell, position)) ++visible;
  return visible;
}

std::vector<FuelViewpoint> sampleViewpoints(const mapping::TrackedFrontier& cluster, const FuelStrategyParams& p,
                                            const SensorView& view, const planning::PathPlanner& planner,
                                            const mapping::FrontierTracker& tracker) {
  std::vector<FuelViewpoint> views;
  if (cluster.filtered.empty()) return views;
  const double dphi = p.candidate_dphi_deg * kDeg;
  const int per_ring = int(std::ceil(2 * M_PI / dphi - 1e-9));
  for (int ring = 0; ring <= p.candidate_rnum; ++ring) {
    const double rc = p.candidate_rmin_m + (p.candidate_rmax_m - p.candidate_rmin_m) * ring / p.candidate_rnum;
    for (int k = 0; k < per_ring; ++k) {
      const double phi = -M_PI + k * dphi;
      const Eigen::Vector3d sample = cluster.centroid + rc * Eigen::Vector3d(std::cos(phi), std::sin(phi), 0.0);
      if (!planner.isValid(sample)) continue;
      // Facing the cells' mean bearing (FUEL averages the angles to its first cell's).
      const double ref = bearing(sample, cluster.filtered.front());
      double offset = 0.0;
      for (const Eigen::Vector3d& c : cluster.filtered) offset += std::remainder(bearing(sample, c) - ref, 2 * M_PI);
      const double yaw = std::remainder(ref + offset / double(cluster.filtered.size()), 2 * M_PI);
      const int visible = countVisibleCells(sample, yaw, cluster.filtered, view, tracker);
      if (visible > p.min_visible_cells) views.push_back({sample, yaw, visible});
    }
  }
  std::stable_sort(views.begin(), views.end(), [](const FuelViewpoint& a, const FuelViewpoint& b) { return a.visible > b.visible; });
  return views;
}

FreeSpaceLengths::FreeSpaceLengths(const mapping::FrontierTracker& tracker, const Eigen::AlignedBox3d& box,
                                   double step_m, double clearance_m, double resolution_m)
    : tracker_(tracker), origin_(box.min()), step_(step_m), clearance_(clearance_m), resolution_(resolution_m) {
  dims_ = (box.sizes() / step_m).array().floor().cast<int>().max(1).matrix();
  state_.assign(std::size_t(dims_.prod()), 0);
  const int reach = int(std::ceil(clearance_m / resolution_m));
  for (int x = -reach; x <= reach; ++x)
    for (int y = -reach; y <= reach; ++y)
      for (int z = -reach; z <= reach; ++z)
        if (resolution_m * Eigen::Vector3d(x, y, z).norm() <= clearance_m + 1e-9) body_.push_back(resolution_m * Eigen::Vector3d(x, y, z));
}

Eigen::Vector3d FreeSpaceLengths::position(long node) const {
  const long nx = dims_.x(), ny = dims_.y();
  return origin_ + step_ * (Eigen::Vector3d(double(node % nx), double(node / nx % ny), double(node / (nx * ny))).array() + 0.5).matrix();
}

bool FreeSpaceLengths::fits(const Eigen::Vector3d& p) const {
  return std::all_of(body_.begin(), body_.end(),
                     [&](const Eigen::Vector3d& o) { return tracker_.occupancy(p + o) == mapping::Occupancy::Free; });
}

bool FreeSpaceLengths::open(long node) {
  std::int8_t& s = state_[std::size_t(node)];
  if (s == 0) s = fits(position(node)) ? 1 : -1;
  return s > 0;
}

bool FreeSpaceLengths::straight(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  const int steps = std::max(1, int(std::ceil((b - a).norm() / resolution_)));
  for (int k = 0; k <= steps; ++k)
    if (!fits(a + (b - a) * (double(k) / steps))) return false;
  return true;
}

void FreeSpaceLengths::forget(const Eigen::AlignedBox3d& region) {
  if (region.isEmpty()) return;
  const double reach = clearance_ + step_;
  const Eigen::Vector3i lo = ((region.min().array() - reach - origin_.array()) / step_).floor().cast<int>().max(0).matrix();
  const Eigen::Vector3i hi = ((region.max().array() + reach - origin_.array()) / step_).ceil().cast<int>().min(dims_.array() - 1).matrix();
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) state_[(std::size_t(z) * std::size_t(dims_.y()) + std::size_t(y)) * std::size_t(dims_.x()) + std::size_t(x)] = 0;
}

long FreeSpaceLengths::nodeNear(const Eigen::Vector3d& p) {
  const Eigen::Vector3i c = ((p - origin_) / step_).array().floor().cast<int>().matrix();
  long best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const Eigen::Vector3i n = c + Eigen::Vector3i(dx, dy, dz);
        if ((n.array() < 0).any() || (n.array() >= dims_.array()).any()) continue;
        const long node = (long(n.z()) * dims_.y() + n.y()) * dims_.x() + n.x();
        const double d = (position(node) - p).norm();
        if (d < best_d && d <= 1.5 * step_ && open(node)) best = node, best_d = d;
      }
  return best;
}

std::vector<double> FreeSpaceLengths::lengthsFrom(const Eigen::Vector3d& source, const std::vector<Eigen::Vector3d>& targets) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> out(targets.size(), inf);
  const long start = nodeNear(source);
  if (start < 0) return out;
  std::vector<long> goal(targets.size());
  std::unordered_map<long, std::vector<std::size_t>> wanted;  // node -> targets there
  for (std::size_t k = 0; k < targets.size(); ++k)
    if ((goal[k] = nodeNear(targets[k])) >= 0) wanted[goal[k]].push_back(k);
  std::vector<double> dist(state_.size(), inf);
  dist[std::size_t(start)] = 0.0;
  using Item = std::pair<double, long>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  queue.push({0.0, start});
  std::size_t left = wanted.size();
  const long nx = dims_.x(), ny = dims_.y();
  while (!queue.empty() && left > 0) {
    const auto [d, node] = queue.top();
    queue.pop();
    if (d > dist[std::size_t(node)]) continue;
    const auto hit = wanted.find(node);
    if (hit != wanted.end()) {
      for (const std::size_t k : hit->second)
        out[k] = (source - position(start)).norm() + d + (targets[k] - position(node)).norm();
      wanted.erase(hit);
      --left;
    }
    const long x = node % nx, y = node / nx % ny, z = node / (nx * ny);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (!(dx || dy || dz)) continue;
          const long X = x + dx, Y = y + dy, Z = z + dz;
          if (X < 0 || Y < 0 || Z < 0 || X >= nx || Y >= ny || Z >= dims_.z()) continue;
          const long next = (Z * ny + Y) * nx + X;
          if (!open(next)) continue;
          const double nd = d + step_ * std::sqrt(double(dx * dx + dy * dy + dz * dz));
          if (nd < dist[std::size_t(next)]) {
            dist[std::size_t(next)] = nd;
            queue.push({nd, next});
          }
        }
  }
  return out;
}

double fuelLegCost(double path_length_m, const Eigen::Vector3d& from, double yaw_from, const Eigen::Vector3d& to,
                   double yaw_to, const Eigen::Vector3d& motion, const planning::FlightLimits& limits, double w_dir) {
  // max(travel, turn) with the motion term added to the travel: the larger of the plain
  // lower bound and the travel with the term, as the term is never negative.
  double consistency = 0.0;
  const Eigen::Vector3d leg = to - from;
  if (motion.norm() > 1e-3 && leg.norm() > 1e-9)
    consistency = w_dir * std::acos(std::clamp(motion.normalized().dot(leg.normalized()), -1.0, 1.0));
  return std::max(planning::flightTimeLowerBound(path_length_m, yaw_to - yaw_from, limits),
                  path_length_m / limits.vmax + consistency);
}

Eigen::MatrixXd fuelTourCosts(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& yaws,
                              const Eigen::Vector3d& motion, const std::function<double(int i, int j)>& length,
                              const planning::FlightLimits& limits, double w_dir) {
  const int n = int(points.size());
  Eigen::MatrixXd cost = Eigen::MatrixXd::Zero(n, n);
  for (int j = 1; j < n; ++j) cost(0, j) = fuelLegCost(length(0, j), points[0], yaws[0], points[j], yaws[j], motion, limits, w_dir);
  for (int i = 1; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      cost(i, j) = cost(j, i) =
          fuelLegCost(length(i, j), points[i], yaws[i], points[j], yaws[j], Eigen::Vector3d::Zero(), limits, w_dir);
  return cost;
}

std::vector<int> refineLocalTour(const std::vector<std::vector<FuelViewpoint>>& groups, const RefineLeg& leg) {
  if (groups.empty() || std::any_of(groups.begin(), groups.end(), [](const auto& g) { return g.empty(); })) return {};
  const std::size_t layers = groups.size();
  // Of the last group only its first (best) viewpoint is a node, as in FUEL's graph.
  const auto width = [&](std::size_t k) { return k + 1 == layers ? std::size_t(1) : groups[k].size(); };
  std::vector<std::vector<double>> best(layers);
  std::vector<std::vector<int>> parent(layers);
  for (std::size_t k = 0; k < layers; ++k) {
    best[k].assign(width(k), std::numeric_limits<double>::infinity());
    parent[k].assign(width(k), 0);
    for (std::size_t j = 0; j < width(k); ++j) {
      if (k == 0) {
        best[k][j] = leg(-1, nullptr, groups[k][j]);
        continue;
      }
      for (std::size_t i = 0; i < width(k - 1); ++i) {
        const double c = best[k - 1][i] + leg(int(k) - 1, &groups[k - 1][i], groups[k][j]);
        if (c < best[k][j]) best[k][j] = c, parent[k][j] = int(i);
      }
    }
  }
  std::vector<int> chosen(layers, 0);
  for (std::size_t k = layers; k-- > 1;) chosen[k - 1] = parent[k][std::size_t(chosen[k])];
  return chosen;
}

}  // namespace mission
