#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <random>
#include <string>
#include <vector>

#include "sim_world/trajectory.hpp"
#include "sim_world/world.hpp"

namespace sim_world {

/// One beam's measurement, in the map frame as the map receives it (the estimated pose).
struct Return {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< sensor position when the beam fired
  Eigen::Vector3d end = Eigen::Vector3d::Zero();     ///< measured point, or max range if no hit
  bool hit = false;  ///< false: nothing within max range (the map may clear free space along it)
  double t = 0.0;    ///< s, when the beam fired
};

/// One sweep. Dropped beams (no valid echo, or closer than the minimum range) are absent.
struct SensorScan {
  std::vector<Return> returns;
  double t0 = 0.0;  ///< s, start of the sweep
};

/// Range noise and dropouts shared by every sensor.
struct SensorNoise {
  double range_sigma = 0.0;  ///< m, standard deviation of the Gaussian range error
  double dropout = 0.0;      ///< probability that a beam gives no valid measurement
};

/// Where a sensor sits on the vehicle (body frame: x forward, y left, z up), in plain numbers.
struct MountPose {
  double x = 0.0, y = 0.0, z = 0.0;           ///< m
  double roll = 0.0, pitch = 0.0, yaw = 0.0;  ///< rad, applied as Rz(yaw) Ry(pitch) Rx(roll)
};

/// A sensor of fixed beams fired one after another over a sweep. Each beam is cast from the
/// vehicle's true pose at its own firing time (so motion during a sweep bends the scan, as on
/// a real vehicle) and reported in the estimated pose at that time.
class Sensor {
 public:
  virtual ~Sensor() = default;
  virtual std::string name() const = 0;
  double rateHz() const { return rate_hz_; }
  double maxRange() const { return max_range_; }
  std::size_t beamCount() const { return beams_.size(); }

  /// The sweep that starts at `t0` along `trajectory`; `rng` draws noise and dropouts.
  SensorScan scan(const World& world, const Trajectory& trajectory, double t0, std::mt19937& rng) const;
  /// Every sweep that starts in [t_begin, t_end), one each 1 / rateHz() from t_begin.
  std::vector<SensorScan> scans(const World& world, const Trajectory& trajectory, double t_begin,
                                double t_end, std::mt19937& rng) const;

 protected:
  /// A beam of the pattern: direction in the sensor frame, firing time after the sweep start.
  struct Beam {
    Eigen::Vector3d direction;
    double dt;
  };
  Sensor(std::vector<Beam> beams, double rate_hz, double min_range, double max_range,
         SensorNoise noise, MountPose mount);
  /// Extra rotation of the sensor at time t (a rotating or nodding mount); identity if fixed.
  virtual Eigen::Matrix3d mountMotion(double t) const;

 private:
  std::vector<Beam> beams_;
  double rate_hz_, min_range_, max_range_;
  SensorNoise noise_;
  Eigen::Vector3d mount_position_;
  Eigen::Matrix3d mount_rotation_;
};

/// The paper's scanner, a Hokuyo UTM-30LX-like 2-D fan. In the sensor frame the fan lies in the
/// y-z plane, its middle beam along -z: mounted level under the vehicle it looks straight down
/// and sweeps across the flight direction, a push-broom. On a rotating mount the fan turns about
/// the sensor's z axis (full 3-D coverage while hovering); on a nodding mount it tilts about y.
struct Hokuyo2DParams {
  enum class Motion { Fixed, Rotating, Nodding };
  double fov_deg = 270.0;
  int beams = 1081;           ///< 0.25 deg steps
  double min_range = 0.1;     ///< m
  double max_range = 30.0;    ///< m
  double rate_hz = 40.0;      ///< sweeps per second (one mirror turn each; 3/4 of it measured)
  SensorNoise noise{0.01, 0.0};
  MountPose mount{0.0, 0.0, -0.15, 0.0, 0.0, 0.0};
  Motion motion = Motion::Fixed;
  double motion_rate_hz = 0.5;     ///< turns (rotating) or nods (nodding) per second
  double nod_amplitude_deg = 45.0; ///< nodding: tilt either way
};

class Hokuyo2D : public Sensor {
 public:
  explicit Hokuyo2D(const Hokuyo2DParams& params = {});
  std::string name() const override { return "hokuyo2d"; }
  const Hokuyo2DParams& params() const { return params_; }

 protected:
  Eigen::Matrix3d mountMotion(double t) const override;

 private:
  Hokuyo2DParams params_;
};

/// A 16-beam spinning 3-D LIDAR (VLP-16-like), spinning about its z axis, mounted upright.
struct SpinningLidarParams {
  int channels = 16;
  double elevation_min_deg = -15.0, elevation_max_deg = 15.0;
  double azimuth_step_deg = 0.2;
  double min_range = 0.5, max_range = 100.0;  ///< m
  double rate_hz = 10.0;
  SensorNoise noise{0.03, 0.0};
  MountPose mount{0.0, 0.0, 0.1, 0.0, 0.0, 0.0};
};

class SpinningLidar : public Sensor {
 public:
  explicit SpinningLidar(const SpinningLidarParams& params = {});
  std::string name() const override { return "spinning_lidar"; }
};

/// A pinhole depth camera looking along its x axis (image rows along -z, columns along -y);
/// every pixel at the same instant (global shutter). Range is measured along the pixel ray.
struct DepthCameraParams {
  double hfov_deg = 90.0, vfov_deg = 60.0;
  int width = 160, height = 106;
  double min_range = 0.3, max_range = 10.0;  ///< m
  double rate_hz = 15.0;
  SensorNoise noise{0.01, 0.0};
  MountPose mount{0.1, 0.0, 0.0, 0.0, 0.0, 0.0};
};

class DepthCamera : public Sensor {
 public:
  explicit DepthCamera(const DepthCameraParams& params = {});
  std::string name() const override { return "depth_camera"; }
};

/// Depth cameras as indoor exploration planners fly them: their fields of view and range,
/// pixels at about the default's 0.56 deg spacing. The mission YAML selects one
/// (`sensors.depth_camera.preset`).
enum class DepthCameraPreset {
  Custom,       ///< the fields as given
  Indoor80x60,  ///< 80 x 60 deg to 4.5 m, 144 x 108 pixels: FUEL's benchmark camera (Zhou et al. 2021)
  Indoor90x74,  ///< 90 x 73.7 deg to 5 m, 160 x 131 pixels: a 640 x 480 camera of 320 px focal length
};

/// `base` with the preset's fields of view, pixels and maximum range; its rate, noise, minimum
/// range and mount kept. Custom: `base` as it is.
DepthCameraParams withPreset(DepthCameraParams base, DepthCameraPreset preset);

}  // namespace sim_world
