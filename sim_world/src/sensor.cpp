#include "sim_world/sensor.hpp"

#include <cmath>
#include <stdexcept>

namespace sim_world {

namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Matrix3d rotation(const MountPose& m) {
  return (Eigen::AngleAxisd(m.yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(m.pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(m.roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

void require(bool ok, const std::string& sensor, const std::string& what) {
  if (!ok) throw std::invalid_argument("sim_world::" + sensor + ": " + what);
}

void checkCommon(const std::string& sensor, double rate_hz, double min_range, double max_range,
                 const SensorNoise& noise) {
  require(rate_hz > 0.0 && std::isfinite(rate_hz), sensor, "rate_hz must be positive");
  require(min_range >= 0.0 && max_range > min_range && std::isfinite(max_range), sensor,
          "need 0 <= min_range < max_range");
  require(noise.range_sigma >= 0.0 && std::isfinite(noise.range_sigma), sensor,
          "noise.range_sigma must be >= 0");
  require(noise.dropout >= 0.0 && noise.dropout <= 1.0, sensor, "noise.dropout must be in [0, 1]");
}

}  // namespace

Sensor::Sensor(std::vector<Beam> beams, double rate_hz, double min_range, double max_range,
               SensorNoise noise, MountPose mount)
    : beams_(std::move(beams)),
      rate_hz_(rate_hz),
      min_range_(min_range),
      max_range_(max_range),
      noise_(noise),
      mount_position_(mount.x, mount.y, mount.z),
      mount_rotation_(rotation(mount)) {}

Eigen::Matrix3d Sensor::mountMotion(double) const { return Eigen::Matrix3d::Identity(); }

SensorScan Sensor::scan(const World& world, const Trajectory& trajectory, double t0,
                        std::mt19937& rng) const {
  // The sensor's directions at each beam's firing time, from the true and the estimated pose.
  std::vector<RayQuery> rays(beams_.size());
  std::vector<RayQuery> reported(beams_.size());
  for (std::size_t i = 0; i < beams_.size(); ++i) {
    const double t = t0 + beams_[i].dt;
    const Eigen::Matrix3d sensor = mount_rotation_ * mountMotion(t);
    const Eigen::Vector3d in_body = sensor * beams_[i].direction;
    auto place = [&](const Pose& p) {
      const double c = std::cos(p.yaw), s = std::sin(p.yaw);
      auto turn = [&](const Eigen::Vector3d& v) { return Eigen::Vector3d(c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z()); };
      return RayQuery{p.position + turn(mount_position_), turn(in_body), max_range_};
    };
    rays[i] = place(trajectory.pose(t));
    reported[i] = place(trajectory.estimatedPose(t));
  }
  const std::vector<double> ranges = world.raycast(rays);

  std::bernoulli_distribution drop(noise_.dropout);
  std::normal_distribution<double> error(0.0, 1.0);
  SensorScan scan;
  scan.t0 = t0;
  scan.returns.reserve(beams_.size());
  for (std::size_t i = 0; i < beams_.size(); ++i) {
    // Draw both for every beam, so one beam's fate does not shift the others' random numbers.
    const bool dropped = noise_.dropout > 0.0 && drop(rng);
    const double e = noise_.range_sigma > 0.0 ? noise_.range_sigma * error(rng) : 0.0;
    const bool hit = std::isfinite(ranges[i]);
    const double range = hit ? ranges[i] + e : max_range_;
    if (dropped || range < min_range_) continue;
    const RayQuery& r = reported[i];
    scan.returns.push_back({r.origin, r.origin + range * r.direction, hit, t0 + beams_[i].dt});
  }
  return scan;
}

std::vector<SensorScan> Sensor::scans(const World& world, const Trajectory& trajectory, double t_begin,
                                      double t_end, std::mt19937& rng) const {
  if (!std::isfinite(t_begin) || !std::isfinite(t_end))
    throw std::invalid_argument("sim_world::Sensor::scans: t_begin and t_end must be finite");
  std::vector<SensorScan> out;
  for (long k = 0;; ++k) {
    const double t0 = t_begin + k / rate_hz_;
    if (t0 >= t_end) break;
    out.push_back(scan(world, trajectory, t0, rng));
  }
  return out;
}

// ---- Hokuyo2D ---------------------------------------------------------------------------

namespace {

std::vector<Eigen::Vector3d> fanDirections(const Hokuyo2DParams& p) {
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < p.beams; ++i) {
    const double a = (-0.5 * p.fov_deg + p.fov_deg * i / (p.beams - 1)) * kDeg;
    out.emplace_back(0.0, std::sin(a), -std::cos(a));
  }
  return out;
}

}  // namespace

Hokuyo2D::Hokuyo2D(const Hokuyo2DParams& p)
    : Sensor(
          [&] {
            require(p.beams >= 2, "Hokuyo2D", "beams must be >= 2");
            require(p.fov_deg > 0.0 && p.fov_deg <= 360.0, "Hokuyo2D", "fov_deg must be in (0, 360]");
            checkCommon("Hokuyo2D", p.rate_hz, p.min_range, p.max_range, p.noise);
            require(p.motion == Hokuyo2DParams::Motion::Fixed || p.motion_rate_hz > 0.0, "Hokuyo2D",
                    "motion_rate_hz must be positive for a moving mount");
            // The mirror turns once per sweep; beam i fires when it passes the beam's angle.
            const double step_time = p.fov_deg / 360.0 / p.rate_hz / (p.beams - 1);
            std::vector<Beam> beams;
            const auto dirs = fanDirections(p);
            for (int i = 0; i < p.beams; ++i) beams.push_back({dirs[i], i * step_time});
            return beams;
          }(),
          p.rate_hz, p.min_range, p.max_range, p.noise, p.mount),
      params_(p) {}

Eigen::Matrix3d Hokuyo2D::mountMotion(double t) const {
  const double phase = 2.0 * M_PI * params_.motion_rate_hz * t;
  switch (params_.motion) {
    case Hokuyo2DParams::Motion::Rotating:
      return Eigen::AngleAxisd(phase, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    case Hokuyo2DParams::Motion::Nodding:
      return Eigen::AngleAxisd(params_.nod_amplitude_deg * kDeg * std::sin(phase), Eigen::Vector3d::UnitY())
          .toRotationMatrix();
    case Hokuyo2DParams::Motion::Fixed:
      break;
  }
  return Eigen::Matrix3d::Identity();
}

// ---- SpinningLidar ----------------------------------------------------------------------

SpinningLidar::SpinningLidar(const SpinningLidarParams& p)
    : Sensor(
          [&] {
            require(p.channels >= 1, "SpinningLidar", "channels must be >= 1");
            require(p.azimuth_step_deg > 0.0 && p.azimuth_step_deg <= 360.0, "SpinningLidar",
                    "azimuth_step_deg must be in (0, 360]");
            require(p.elevation_max_deg >= p.elevation_min_deg, "SpinningLidar",
                    "elevation_max_deg must be >= elevation_min_deg");
            checkCommon("SpinningLidar", p.rate_hz, p.min_range, p.max_range, p.noise);
            const int columns = static_cast<int>(std::lround(360.0 / p.azimuth_step_deg));
            std::vector<Beam> beams;
            beams.reserve(static_cast<std::size_t>(columns) * p.channels);
            for (int c = 0; c < columns; ++c) {
              const double az = c * p.azimuth_step_deg * kDeg, dt = c / (columns * p.rate_hz);
              for (int k = 0; k < p.channels; ++k) {
                const double el = (p.channels == 1 ? p.elevation_min_deg
                                                   : p.elevation_min_deg + (p.elevation_max_deg - p.elevation_min_deg) *
                                                                               k / (p.channels - 1)) * kDeg;
                beams.push_back({Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                                 std::sin(el)),
                                 dt});
              }
            }
            return beams;
          }(),
          p.rate_hz, p.min_range, p.max_range, p.noise, p.mount) {}

// ---- DepthCamera ------------------------------------------------------------------------

DepthCamera::DepthCamera(const DepthCameraParams& p)
    : Sensor(
          [&] {
            require(p.width >= 1 && p.height >= 1, "DepthCamera", "width and height must be >= 1");
            require(p.hfov_deg > 0.0 && p.hfov_deg < 180.0 && p.vfov_deg > 0.0 && p.vfov_deg < 180.0,
                    "DepthCamera", "hfov_deg and vfov_deg must be in (0, 180)");
            checkCommon("DepthCamera", p.rate_hz, p.min_range, p.max_range, p.noise);
            const double tx = std::tan(0.5 * p.hfov_deg * kDeg), ty = std::tan(0.5 * p.vfov_deg * kDeg);
            std::vector<Beam> beams;
            beams.reserve(static_cast<std::size_t>(p.width) * p.height);
            for (int r = 0; r < p.height; ++r) {
              for (int c = 0; c < p.width; ++c) {
                const double u = 2.0 * (c + 0.5) / p.width - 1.0, v = 2.0 * (r + 0.5) / p.height - 1.0;
                beams.push_back({Eigen::Vector3d(1.0, -u * tx, -v * ty).normalized(), 0.0});
              }
            }
            return beams;
          }(),
          p.rate_hz, p.min_range, p.max_range, p.noise, p.mount) {}

DepthCameraParams withPreset(DepthCameraParams p, DepthCameraPreset preset) {
  switch (preset) {
    case DepthCameraPreset::Indoor80x60:
      p.hfov_deg = 80.0, p.vfov_deg = 60.0, p.width = 144, p.height = 108, p.max_range = 4.5;
      break;
    case DepthCameraPreset::Indoor90x74:
      p.hfov_deg = 90.0, p.vfov_deg = 2.0 * std::atan(240.0 / 320.0) / kDeg, p.width = 160, p.height = 131;
      p.max_range = 5.0;
      break;
    case DepthCameraPreset::Custom:
      break;
  }
  return p;
}

}  // namespace sim_world
