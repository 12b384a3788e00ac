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

SensorView SensorView::of(const config::MissionConfig& c) {
  const auto fused = [&](double sensor_range) {
    return c.map.max_range > 0.0 ? std::min(sensor_range, c.map.max_range) : sensor_range;
  };
  switch (c.mission.sensor) {
    case config::SensorKind::DepthCamera:
      return frustum(c.camera.hfov_deg, c.camera.vfov_deg, fused(c.camera.max_range), c.camera.mount);
    case config::SensorKind::Lidar3D:
      return band(c.lidar.elevation_min_deg, c.lidar.elevation_max_deg, fused(c.lidar.max_range), 0.0);
    case config::SensorKind::Hokuyo2D: {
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

std::vector<FuelViewpoint> sampleViewpoints(const mapping::TrackedFrontier& cluster, const config::FuelStrategyParams& p,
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

FreeSpaceLengths::Lattice::Lattice(const Eigen::AlignedBox3d& box, double step_m)
    : origin(box.min()), dims((box.sizes() / step_m).array().floor().cast<int>().max(1).matrix()), step(step_m),
      state(std::size_t(dims.prod()), 0) {}

long FreeSpaceLengths::Lattice::index(const Eigen::Vector3i& c) const {
  return (long(c.z()) * dims.y() + c.y()) * dims.x() + c.x();
}

bool FreeSpaceLengths::Lattice::inside(const Eigen::Vector3i& c) const {
  return (c.array() >= 0).all() && (c.array() < dims.array()).all();
}

Eigen::Vector3i FreeSpaceLengths::Lattice::coords(long i) const {
  return {int(i % dims.x()), int(i / dims.x() % dims.y()), int(i / (long(dims.x()) * dims.y()))};
}

Eigen::Vector3d FreeSpaceLengths::Lattice::position(long i) const {
  return origin + step * (coords(i).cast<double>().array() + 0.5).matrix();
}

void FreeSpaceLengths::Lattice::forget(const Eigen::AlignedBox3d& region, double reach) {
  if (region.isEmpty()) return;
  const Eigen::Vector3i lo = ((region.min().array() - reach - origin.array()) / step).floor().cast<int>().max(0).matrix();
  const Eigen::Vector3i hi = ((region.max().array() + reach - origin.array()) / step).ceil().cast<int>().min(dims.array() - 1).matrix();
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) state[std::size_t(index({x, y, z}))] = 0;
}

FreeSpaceLengths::FreeSpaceLengths(const mapping::FrontierTracker& tracker, const Eigen::AlignedBox3d& box,
                                   double step_m, double clearance_m, double resolution_m)
    : tracker_(tracker), clearance_(clearance_m), nodes_(box, step_m), cells_(tracker.bounds(), resolution_m) {
  const int reach = int(std::ceil(clearance_m / resolution_m));
  for (int x = -reach; x <= reach; ++x)
    for (int y = -reach; y <= reach; ++y)
      for (int z = -reach; z <= reach; ++z)
        if (resolution_m * Eigen::Vector3d(x, y, z).norm() <= clearance_m + 1e-9) body_.push_back(resolution_m * Eigen::Vector3d(x, y, z));
}

bool FreeSpaceLengths::fits(Lattice& lattice, long i) {
  std::int8_t& s = lattice.state[std::size_t(i)];
  if (s == 0) {
    const Eigen::Vector3d p = lattice.position(i);
    s = std::all_of(body_.begin(), body_.end(),
                    [&](const Eigen::Vector3d& o) { return tracker_.occupancy(p + o) == mapping::Occupancy::Free; })
            ? 1
            : -1;
  }
  return s > 0;
}

void FreeSpaceLengths::forget(const Eigen::AlignedBox3d& region) {
  nodes_.forget(region, clearance_ + nodes_.step);
  cells_.forget(region, clearance_ + cells_.step);
}

bool FreeSpaceLengths::straight(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const int steps = std::max(1, int(std::ceil((b - a).norm() / cells_.step)));
  for (int k = 0; k <= steps; ++k) {
    const Eigen::Vector3d p = a + (b - a) * (double(k) / steps);
    const Eigen::Vector3i c = ((p - cells_.origin) / cells_.step).array().floor().cast<int>().matrix();
    if (!cells_.inside(c) || !fits(cells_, cells_.index(c))) return false;
  }
  return true;
}

long FreeSpaceLengths::nodeNear(const Eigen::Vector3d& p) {
  const Eigen::Vector3i c = ((p - nodes_.origin) / nodes_.step).array().floor().cast<int>().matrix();
  long best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const Eigen::Vector3i n = c + Eigen::Vector3i(dx, dy, dz);
        if (!nodes_.inside(n)) continue;
        const long node = nodes_.index(n);
        const double d = (nodes_.position(node) - p).norm();
        if (d < best_d && d <= 1.5 * nodes_.step && fits(nodes_, node)) best = node, best_d = d;
      }
  return best;
}

std::vector<double> FreeSpaceLengths::lengthsFrom(const Eigen::Vector3d& source, const std::vector<Eigen::Vector3d>& targets) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> out(targets.size(), inf);
  const long start = nodeNear(source);
  if (start < 0) return out;
  std::unordered_map<long, std::vector<std::size_t>> wanted;  // node -> targets there
  for (std::size_t k = 0; k < targets.size(); ++k) {
    const long goal = nodeNear(targets[k]);
    if (goal >= 0) wanted[goal].push_back(k);
  }
  std::vector<double> dist(nodes_.state.size(), inf);
  dist[std::size_t(start)] = 0.0;
  using Item = std::pair<double, long>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  queue.push({0.0, start});
  while (!queue.empty() && !wanted.empty()) {
    const auto [d, node] = queue.top();
    queue.pop();
    if (d > dist[std::size_t(node)]) continue;
    const auto hit = wanted.find(node);
    if (hit != wanted.end()) {
      for (const std::size_t k : hit->second)
        out[k] = (source - nodes_.position(start)).norm() + d + (targets[k] - nodes_.position(node)).norm();
      wanted.erase(hit);
    }
    const Eigen::Vector3i c = nodes_.coords(node);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const Eigen::Vector3i n = c + Eigen::Vector3i(dx, dy, dz);
          if (!(dx || dy || dz) || !nodes_.inside(n)) continue;
          const long next = nodes_.index(n);
          if (!fits(nodes_, next)) continue;
          const double nd = d + nodes_.step * std::sqrt(double(dx * dx + dy * dy + dz * dz));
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
