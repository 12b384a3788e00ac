#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <map>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>

#include "config/config_section.hpp"
#include "config/mission_config.hpp"

namespace fs = std::filesystem;

namespace {

class ConfigFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("nbv_config_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& contents, const std::string& name = "mission.yaml") const {
    const fs::path file = dir_ / name;
    std::ofstream(file, std::ios::binary) << contents;
    return file;
  }

  /// The message of the std::invalid_argument that loading `yaml` throws, or "" if none.
  std::string rejection(const std::string& yaml) const {
    try {
      config::loadMissionConfig(write(yaml));
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_;
};

void expectDefaults(const config::MissionConfig& c) {
  const config::MissionConfig d;
  EXPECT_EQ(c.mission.flight_time_budget_s, 900.0);
  EXPECT_EQ(c.mission.coverage_target, 0.95);
  EXPECT_EQ(c.mission.reserve_s, d.mission.reserve_s);
  EXPECT_EQ(c.mission.takeoff_altitude_m, d.mission.takeoff_altitude_m);
  EXPECT_EQ(c.mission.min_gain_threshold, d.mission.min_gain_threshold);
  EXPECT_EQ(c.mission.max_rounds, d.mission.max_rounds);
  EXPECT_EQ(c.mission.sensor, d.mission.sensor);
  EXPECT_EQ(c.mission.seed, d.mission.seed);
  EXPECT_EQ(c.vehicle.size, d.vehicle.size);
  EXPECT_EQ(c.planning.limits.vmax, d.planning.limits.vmax);
  EXPECT_EQ(c.planning.limits.amax, d.planning.limits.amax);
  EXPECT_EQ(c.planning.limits.yaw_rate, d.planning.limits.yaw_rate);
  EXPECT_EQ(c.flight_export.altitude_frame, d.flight_export.altitude_frame);
  EXPECT_EQ(c.flight_export.autopilot, d.flight_export.autopilot);
  EXPECT_EQ(c.flight_export.end, d.flight_export.end);
  EXPECT_EQ(c.flight_export.acceptance_radius, d.flight_export.acceptance_radius);
  EXPECT_EQ(c.flight_export.nbv_hold_s, d.flight_export.nbv_hold_s);
  EXPECT_EQ(c.flight_export.min_altitude_m, d.flight_export.min_altitude_m);
  EXPECT_EQ(c.flight_export.max_altitude_m, d.flight_export.max_altitude_m);
}

/// A struct with every kind of field the binder supports.
enum class Shape { Sphere, Box };
struct Everything {
  double ratio = 0.5;
  float radius = 0.1f;
  std::uint32_t count = 16384;
  int offset = -3;
  bool enabled = true;
  std::string name = "urban";
  Shape shape = Shape::Box;
  Eigen::Vector3f gap = {1.5f, -2.0f, 0.25f};
  Eigen::Vector3d box_min = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
};

config::ConfigSection bind(Everything& e) {
  config::ConfigSection root("test struct");
  root.section("all", "every kind")
      .add("ratio", e.ratio, "a ratio", "", config::Range::between(0.0, 1.0))
      .add("radius", e.radius, "a radius", "m", config::Range::positive())
      .add("count", e.count, "a count")
      .add("offset", e.offset, "an offset", "cells")
      .add("enabled", e.enabled, "a switch")
      .add("name", e.name, "a name")
      .addChoice("shape", e.shape, {{"sphere", Shape::Sphere}, {"box", Shape::Box}}, "a shape")
      .add("gap", e.gap, "a position", "m")
      .add("box_min", e.box_min, "a corner", "m", config::Range::any().allowInfinite());
  return root;
}

}  // namespace

TEST_F(ConfigFile, EmptyAndCommentOnlyFilesGiveTheDefaults) {
  expectDefaults(config::loadMissionConfig(write("")));
  expectDefaults(config::loadMissionConfig(write("# nothing set\n\n# still nothing\n")));
  expectDefaults(config::loadMissionConfig(write("mission:\nplanning:\n  flight:\n")));
}

TEST_F(ConfigFile, ValuesOverrideOnlyTheirKeys) {
  const config::MissionConfig c = config::loadMissionConfig(
      write("mission:\n  flight_time_budget_s: 600\n  sensor: lidar3d\n  seed: 42\n"
            "vehicle:\n  size_m: [1.5, 2, 0.5]\nplanning:\n  flight:\n    vmax_mps: 3.5\n"));
  EXPECT_EQ(c.mission.flight_time_budget_s, 600.0);
  EXPECT_EQ(c.mission.sensor, config::SensorKind::Lidar3D);
  EXPECT_EQ(c.mission.seed, 42u);
  EXPECT_EQ(c.vehicle.size, Eigen::Vector3d(1.5, 2.0, 0.5));
  EXPECT_EQ(c.planning.limits.vmax, 3.5);
  EXPECT_EQ(c.planning.limits.amax, config::MissionConfig{}.planning.limits.amax);  // untouched
  EXPECT_FALSE(c.planning.limits.fly_through);  // the default (bench/explore_fuel.yaml turns it on)
  EXPECT_EQ(c.mission.coverage_target, 0.95);
}

TEST_F(ConfigFile, WrongTypesAreRejectedWithTheKeyPath) {
  EXPECT_NE(rejection("planning:\n  flight:\n    vmax_mps: fast\n")
                .find("mission.yaml:3: planning.flight.vmax_mps: expected a number, got \"fast\""),
            std::string::npos)
      << rejection("planning:\n  flight:\n    vmax_mps: fast\n");
  EXPECT_NE(rejection("planning:\n  flight:\n    vmax_mps: \"2.0\"\n")
                .find("planning.flight.vmax_mps: expected a number, got \"2.0\""),
            std::string::npos);
  EXPECT_NE(rejection("planning:\n  flight:\n    vmax_mps: [1, 2]\n")
                .find("planning.flight.vmax_mps: expected a number, got a list"),
            std::string::npos);
  EXPECT_NE(rejection("planning:\n  flight:\n    vmax:\n")
                .find("planning.flight.vmax_mps: expected a number, got nothing"),
            std::string::npos);
  EXPECT_NE(rejection("mission:\n  max_rounds: 2.5\n")
                .find("mission.max_rounds: expected an integer, got \"2.5\""),
            std::string::npos);
  EXPECT_NE(rejection("mission:\n  seed: -1\n")
                .find("mission.seed: expected a non-negative integer, got \"-1\""),
            std::string::npos);
  EXPECT_NE(rejection("mission:\n  sensor: laser\n")
                .find("mission.sensor: expected one of hokuyo2d, lidar3d, depth_camera, got "
                      "\"laser\""),
            std::string::npos);
  EXPECT_NE(
      rejection("vehicle:\n  size_m: [1, 2]\n").find("vehicle.size_m: expected a list of 3 numbers"),
      std::string::npos);
  EXPECT_NE(rejection("vehicle:\n  size_m: [1, x, 2]\n")
                .find("vehicle.size_m[1]: expected a number, got \"x\""),
            std::string::npos);
  EXPECT_NE(rejection("planning: 3\n").find("planning: expected a map of settings, got \"3\""),
            std::string::npos);
  EXPECT_NE(rejection("- a\n- b\n").find("top level: expected a map of settings, got a list"),
            std::string::npos);
}

TEST_F(ConfigFile, UnknownKeysAreRejectedWithTheKeyPath) {
  EXPECT_NE(rejection("planning:\n  flight:\n    vmaxx: 3\n")
                .find("planning.flight.vmaxx: unknown key (known here: vmax_mps, amax_mps2, yaw_rate_radps, fly_through, corner_deviation_m)"),
            std::string::npos);
  EXPECT_NE(rejection("nbvv:\n  particles: 3\n").find("nbvv: unknown key"), std::string::npos);
  EXPECT_NE(rejection("fuel:\n  cluster_size_m: 2\n").find("fuel.cluster_size_m: unknown key"), std::string::npos);
  EXPECT_NE(rejection("mission:\n  seed: 1\n  seed: 2\n").find("mission.seed: given twice"),
            std::string::npos);
}

TEST_F(ConfigFile, OutOfRangeValuesAreRejectedWithTheKeyPath) {
  EXPECT_NE(rejection("planning:\n  flight:\n    vmax_mps: -1\n")
                .find("planning.flight.vmax_mps: must be > 0, got -1"),
            std::string::npos);
  EXPECT_NE(rejection("planning:\n  flight:\n    vmax_mps: 0\n").find("must be > 0, got 0"),
            std::string::npos);
  EXPECT_NE(rejection("planning:\n  flight:\n    corner_deviation_m: -0.1\n")
                .find("planning.flight.corner_deviation_m: must be >= 0, got -0.1"),
            std::string::npos);
  EXPECT_NE(rejection("planning:\n  flight:\n    fly_through: sometimes\n").find("planning.flight.fly_through"),
            std::string::npos);
  EXPECT_NE(rejection("mission:\n  coverage_target: 1.5\n")
                .find("mission.coverage_target: must be in (0, 1], got 1.5"),
            std::string::npos);
  EXPECT_NE(rejection("mission:\n  max_rounds: 0\n").find("mission.max_rounds: must be >= 1"),
            std::string::npos);
  EXPECT_NE(rejection("mission:\n  max_rounds: 99999999999\n")
                .find("mission.max_rounds: value 99999999999 does not fit"),
            std::string::npos);
  EXPECT_NE(rejection("mission:\n  reserve_s: .inf\n").find("mission.reserve_s: must be >= 0"),
            std::string::npos);
  EXPECT_NE(rejection("mission:\n  reserve_s: .nan\n").find("mission.reserve_s: expected a number"),
            std::string::npos);
  EXPECT_NE(rejection("mission:\n  reserve_s: 1000\n")
                .find("mission: reserve_s (1000) must be less than flight_time_budget_s (900)"),
            std::string::npos);
  EXPECT_EQ(rejection("mission:\n  reserve_s: 1000\n  flight_time_budget_s: 1200\n"), "");
  EXPECT_NE(rejection("particle:\n  route_by_unknown_in_view: false\n")
                .find("particle: frontier_goals (24) needs route_by_unknown_in_view"),
            std::string::npos);
  EXPECT_EQ(rejection("particle:\n  route_by_unknown_in_view: false\n  frontier_goals: 0\n"), "");
  EXPECT_NE(rejection("particle:\n  nbv_goals: false\n  frontier_goals: 0\n  frontier_fallback: false\n")
                .find("particle: nbv_goals: false, frontier_goals: 0 and frontier_fallback: false leave"),
            std::string::npos);
  EXPECT_EQ(rejection("particle:\n  nbv_goals: false\n  frontier_goals: 0\n"), "") << "the frontier fallback alone";
  EXPECT_NE(rejection("particle:\n  nbv_goals: false\n  gap_weight: 2\n")
                .find("particle: gap_weight (2) needs nbv_goals: true"),
            std::string::npos);
  EXPECT_NE(rejection("particle:\n  route_by_unknown_in_view: false\n  frontier_goals: 0\n  gap_weight: 0.5\n")
                .find("particle: gap_weight (0.5) needs nbv_goals: true"),
            std::string::npos);
  EXPECT_EQ(rejection("particle:\n  gap_weight: 2\n  gap_weight_max_unknown: 400\n"), "");
  EXPECT_NE(rejection("particle:\n  gap_weight: -1\n").find("particle.gap_weight: must be >= 0"), std::string::npos);
  EXPECT_NE(rejection("particle:\n  simulate_below_unknown: -5\n").find("particle.simulate_below_unknown: must be >= 0"),
            std::string::npos);
  EXPECT_NE(rejection("particle:\n  pour_margin_m: -1\n").find("particle.pour_margin_m: must be >= 0"), std::string::npos);
  EXPECT_NE(rejection("particle:\n  pour_min_particles: 0\n").find("particle.pour_min_particles: must be >= 1"),
            std::string::npos);
  EXPECT_NE(rejection("fuel:\n  cluster_size_xy_m: 0\n").find("fuel.cluster_size_xy_m: must be > 0, got 0"),
            std::string::npos);
  EXPECT_NE(rejection("fuel:\n  max_decay: 1.5\n").find("fuel.max_decay: must be in [0, 1], got 1.5"),
            std::string::npos);
  EXPECT_NE(rejection("fuel:\n  candidate_rnum: 0\n").find("fuel.candidate_rnum: must be >= 1"), std::string::npos);
  EXPECT_NE(rejection("fuel:\n  candidate_rmin_m: 3\n")
                .find("fuel: candidate_rmax_m (2.5) must be at least candidate_rmin_m (3)"),
            std::string::npos);
  EXPECT_NE(rejection("export:\n  min_altitude_m: 50\n  max_altitude_m: 30\n")
                .find("export: min_altitude_m (50) must be below max_altitude_m (30)"),
            std::string::npos);
}

TEST_F(ConfigFile, MissingOrNonYamlFilesAreNamed) {
  try {
    config::loadMissionConfig(dir_ / "absent.yaml");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("absent.yaml"), std::string::npos) << e.what();
  }
  try {
    config::loadMissionConfig(write("mission: {budget: [1, 2\n", "broken.yaml"));
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("broken.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not valid YAML"), std::string::npos) << e.what();
  }
  try {
    config::loadMissionConfig(write("just some words\n", "words.txt"));
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("words.txt"), std::string::npos) << e.what();
  }
  try {
    config::loadMissionConfig(dir_);  // a folder, not a file
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(dir_.string()), std::string::npos) << e.what();
  }
}

TEST_F(ConfigFile, DefaultDumpDocumentsEveryKeyAndLoadsBackToTheDefaults) {
  const std::string yaml = config::defaultMissionConfigYaml();
  config::MissionConfig any;
  const std::vector<std::string> keys = config::missionConfigSection(any).keys();
  ASSERT_GE(keys.size(), 12u);
  EXPECT_EQ(keys.front(), "mission.flight_time_budget_s");
  EXPECT_EQ(keys.back(), "world.cloud_voxel_m");
  for (const std::string& path : keys) {
    const std::string key = path.substr(path.rfind('.') + 1);
    const std::size_t at = yaml.find(" " + key + ": ");
    ASSERT_NE(at, std::string::npos) << key;
    // The line above each key is its comment.
    const std::size_t line = yaml.rfind('\n', at);
    const std::size_t comment = yaml.rfind('\n', line - 1);
    EXPECT_NE(yaml.substr(comment + 1, line - comment).find("# "), std::string::npos) << key;
  }
  EXPECT_NE(yaml.find("# maximum speed [m/s], > 0\n    vmax_mps: 2\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("flight_time_budget_s: 900\n"), std::string::npos);
  EXPECT_NE(yaml.find("one of: hokuyo2d, lidar3d, depth_camera"), std::string::npos);
  expectDefaults(config::loadMissionConfig(write(yaml)));
}

TEST_F(ConfigFile, DumpOfChangedValuesLoadsBackToThem) {
  config::MissionConfig changed;
  changed.mission.sensor = config::SensorKind::DepthCamera;
  changed.mission.seed = 1234567890123ull;
  changed.vehicle.size = {0.1, 7.25, 3.0};
  changed.mission.coverage_target = 0.8;
  changed.planning.limits.yaw_rate = 0.7;
  changed.flight_export.autopilot = config::Autopilot::ArduPilot;
  changed.flight_export.end = config::MissionEnd::Land;
  const fs::path file = write(config::missionConfigSection(changed).dump());
  const config::MissionConfig loaded = config::loadMissionConfig(file);
  EXPECT_EQ(loaded.mission.sensor, config::SensorKind::DepthCamera);
  EXPECT_EQ(loaded.mission.seed, 1234567890123ull);
  EXPECT_EQ(loaded.vehicle.size, changed.vehicle.size);
  EXPECT_EQ(loaded.mission.coverage_target, 0.8);
  EXPECT_EQ(loaded.planning.limits.yaw_rate, 0.7);
  EXPECT_EQ(loaded.flight_export.autopilot, config::Autopilot::ArduPilot);
  EXPECT_EQ(loaded.flight_export.end, config::MissionEnd::Land);
}

TEST(ConfigSection, EveryFieldKindLoadsAndDumps) {
  Everything e;
  config::ConfigSection section = bind(e);
  const std::string dumped = section.dump();
  EXPECT_NE(dumped.find("radius: 0.1\n"), std::string::npos) << dumped;  // float digits
  EXPECT_NE(dumped.find("box_min: [-.inf, -.inf, -.inf]\n"), std::string::npos) << dumped;
  EXPECT_NE(dumped.find("name: \"urban\"\n"), std::string::npos) << dumped;
  EXPECT_NE(dumped.find("enabled: true\n"), std::string::npos) << dumped;

  section.loadText(
      "all:\n  ratio: 1\n  radius: 2.5e-1\n  count: 7\n  offset: +4\n  enabled: false\n"
      "  name: \"hills: west\"\n  shape: sphere\n  gap: [0, 1, 2]\n  box_min: [-.inf, 0, 1]\n");
  EXPECT_EQ(e.ratio, 1.0);
  EXPECT_EQ(e.radius, 0.25f);
  EXPECT_EQ(e.count, 7u);
  EXPECT_EQ(e.offset, 4);
  EXPECT_FALSE(e.enabled);
  EXPECT_EQ(e.name, "hills: west");
  EXPECT_EQ(e.shape, Shape::Sphere);
  EXPECT_EQ(e.gap, Eigen::Vector3f(0, 1, 2));
  EXPECT_TRUE(std::isinf(e.box_min.x()) && e.box_min.x() < 0);

  Everything reloaded;
  bind(reloaded).loadText(section.dump());
  EXPECT_EQ(reloaded.name, "hills: west");
  EXPECT_EQ(reloaded.shape, Shape::Sphere);
  EXPECT_EQ(reloaded.box_min.y(), 0.0);

  auto rejected = [&](const std::string& yaml) {
    Everything scratch;
    try {
      bind(scratch).loadText(yaml, "test.yaml");
    } catch (const std::invalid_argument& err) {
      return std::string(err.what());
    }
    return std::string();
  };
  EXPECT_NE(rejected("all:\n  enabled: maybe\n").find("all.enabled: expected true or false"),
            std::string::npos);
  EXPECT_NE(
      rejected("all:\n  count: 5000000000\n").find("all.count: value 5000000000 does not fit"),
      std::string::npos);
  EXPECT_NE(rejected("all:\n  radius: 1e39\n").find("all.radius: value 1e39 does not fit"),
            std::string::npos);
  EXPECT_NE(rejected("all:\n  gap: [0, 1e39, 1]\n").find("all.gap: a component does not fit"),
            std::string::npos);
  EXPECT_NE(rejected("all:\n  gap: [0, .inf, 1]\n").find("all.gap[1]: must be finite"),
            std::string::npos);
  EXPECT_NE(rejected("all:\n  name: [a]\n").find("all.name: expected text, got a list"),
            std::string::npos);
}

TEST(ConfigSection, RegistrationMistakesAreCaught) {
  double x = 0.0;
  config::ConfigSection s;
  EXPECT_THROW(s.add("x", x, ""), std::logic_error);  // undocumented
  s.add("x", x, "documented");
  EXPECT_THROW(s.add("x", x, "again"), std::logic_error);
  EXPECT_THROW(s.add("a.b", x, "dotted"), std::logic_error);
}

TEST(ConfigSection, SectionChecksRunAfterTheSectionLoads) {
  planning::FlightLimits limits;
  config::ConfigSection root;
  config::bindConfig(root.section("flight", "limits"), limits);
  root.check([&limits] {
    if (limits.amax < limits.vmax) throw std::invalid_argument("amax below vmax");
  });
  EXPECT_NO_THROW(root.loadText("flight:\n  vmax_mps: 1\n  amax_mps2: 3\n"));
  try {
    root.loadText("flight:\n  vmax_mps: 4\n", "x.yaml");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("x.yaml:1: top level: amax below vmax"), std::string::npos)
        << e.what();
  }
}

// The benchmark missions under bench/ load (a key renamed since would only show when a
// benchmark is run) and set what their headers say.
TEST(BenchConfigs, LoadAndSetTheirScanner) {
  const fs::path dir = NBV_BENCH_CONFIG_DIR;
  const config::MissionConfig defaults;
  const config::MissionConfig light = config::loadMissionConfig(dir / "explore_light.yaml");
  const config::MissionConfig full = config::loadMissionConfig(dir / "explore_full.yaml");
  const config::MissionConfig noise = config::loadMissionConfig(dir / "explore_noise.yaml");
  EXPECT_EQ(light.hokuyo.beams, 271);
  EXPECT_EQ(noise.hokuyo.beams, 271);
  EXPECT_DOUBLE_EQ(noise.hokuyo.noise.dropout, 0.3);
  EXPECT_EQ(full.hokuyo.beams, defaults.hokuyo.beams);
  const config::MissionConfig indoor = config::loadMissionConfig(dir / "explore_indoor.yaml");
  EXPECT_EQ(indoor.mission.sensor, config::SensorKind::DepthCamera);
  EXPECT_EQ(indoor.camera_preset, sim_world::DepthCameraPreset::Indoor80x60);
  EXPECT_EQ(indoor.camera.max_range, 4.5);
  EXPECT_DOUBLE_EQ(full.hokuyo.rate_hz, defaults.hokuyo.rate_hz);
  // The ablation's switches as files (device lists take a config, not a key): explore_full with one key changed.
  const config::MissionConfig nbvs_off = config::loadMissionConfig(dir / "explore_full_nbvs_off.yaml");
  const config::MissionConfig goals_off = config::loadMissionConfig(dir / "explore_full_frontier_goals_off.yaml");
  EXPECT_FALSE(nbvs_off.particle.nbv_goals);
  EXPECT_EQ(nbvs_off.particle.frontier_goals, defaults.particle.frontier_goals);
  EXPECT_TRUE(goals_off.particle.nbv_goals);
  EXPECT_EQ(goals_off.particle.frontier_goals, 0);
  for (const auto* c : {&light, &full, &nbvs_off, &goals_off}) {
    EXPECT_DOUBLE_EQ(c->coverage.samples_per_m2, 2.0);
    EXPECT_DOUBLE_EQ(c->coverage.voxel_size, 1.0);  // coverage.voxel_size_m
    EXPECT_EQ(c->particle.simulation.cpu_threads, 1u);
  }
  // FUEL's setup: its camera (80 x 60 deg to 4.5 m), vehicle (2 m/s, 2 m/s^2, 0.9 rad/s) and map.
  const config::MissionConfig fuel = config::loadMissionConfig(dir / "explore_fuel.yaml");
  EXPECT_EQ(fuel.mission.sensor, config::SensorKind::DepthCamera);
  EXPECT_DOUBLE_EQ(fuel.camera.hfov_deg, 80.0);
  EXPECT_DOUBLE_EQ(fuel.camera.vfov_deg, 60.0);
  EXPECT_DOUBLE_EQ(fuel.camera.max_range, 4.5);
  EXPECT_DOUBLE_EQ(fuel.map.max_range, 4.5);
  EXPECT_DOUBLE_EQ(fuel.map.resolution, 0.1);
  EXPECT_DOUBLE_EQ(fuel.planning.limits.vmax, 2.0);
  EXPECT_DOUBLE_EQ(fuel.planning.limits.amax, 2.0);
  EXPECT_DOUBLE_EQ(fuel.planning.limits.yaw_rate, 0.9);
  EXPECT_TRUE(fuel.planning.limits.fly_through);
  // Its rest-to-rest variant: the same mission but for the vehicle model.
  const config::MissionConfig rest = config::loadMissionConfig(dir / "explore_fuel_rest.yaml");
  EXPECT_FALSE(rest.planning.limits.fly_through);
  const auto setup = [](const config::MissionConfig& c) {
    const planning::FlightLimits& l = c.planning.limits;
    return std::tie(c.mission.sensor, c.mission.flight_time_budget_s, c.mission.coverage_target, l.vmax, l.amax,
                    l.yaw_rate, l.corner_deviation_m, c.map.resolution, c.vehicle.safety_margin, c.camera.width,
                    c.frontier.goal_radius_m, c.coverage.samples_per_m2);
  };
  EXPECT_TRUE(setup(rest) == setup(fuel));
}

// --print-config shows the fuel section with FUEL's defaults.
TEST(FuelConfig, TheDumpHoldsFuelsDefaults) {
  const std::string yaml = config::defaultMissionConfigYaml();
  for (const char* line : {"fuel:", "cluster_size_xy_m: 2", "candidate_rmin_m: 1.5", "candidate_rmax_m: 2.5",
                           "min_visible_cells: 15", "refined_num: 7", "top_view_num: 15", "max_decay: 0.8", "w_dir: 1.5",
                           "replan_interval_s: 1.5", "max_goal_distance_m: 5"})
    EXPECT_NE(yaml.find(line), std::string::npos) << line;
}

TEST(ConfigSection, AnOptionalIsEmptiedByNullAndDumpedAsTilde) {
  std::optional<Eigen::Vector3d> home;
  std::optional<double> limit = 2.0;
  config::ConfigSection s;
  s.add("home", home, "where", "m").add("limit", limit, "how far", "m", config::Range::positive());
  EXPECT_NE(s.dump().find("# where [m]; ~ = none\nhome: ~\n"), std::string::npos) << s.dump();
  EXPECT_NE(s.dump().find("limit: 2\n"), std::string::npos) << s.dump();
  s.loadText("home: [1, 2, 3]\nlimit: ~\n");
  ASSERT_TRUE(home.has_value());
  EXPECT_EQ(*home, Eigen::Vector3d(1, 2, 3));
  EXPECT_FALSE(limit.has_value());
  s.loadText("home:\nlimit: 0.5\n");
  EXPECT_FALSE(home.has_value());
  EXPECT_EQ(limit, 0.5);
  try {
    s.loadText("limit: -1\n", "o.yaml");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("o.yaml:1: limit: must be > 0, got -1"), std::string::npos) << e.what();
  }
}

TEST_F(ConfigFile, TheWorldSectionSetsAWorldFilesFrameBoxAndHome) {
  const config::MissionConfig c = config::loadMissionConfig(
      write("world:\n  up_axis: y\n  units: mm\n  scale: 2\n  box_min_m: [0, 0, 0]\n  box_max_m: [12, 9, 2.5]\n"
            "  home_m: [1.5, 1.5, 0]\n  floor: true\n"));
  EXPECT_EQ(c.world.up_axis, sim_world::UpAxis::PlusY);
  EXPECT_EQ(c.world.units, sim_world::LengthUnit::Millimetre);
  EXPECT_EQ(c.world.scale, 2.0);
  EXPECT_EQ(c.world.box_max, Eigen::Vector3d(12, 9, 2.5));
  EXPECT_EQ(c.world.home, Eigen::Vector3d(1.5, 1.5, 0));
  EXPECT_TRUE(c.world.floor);
  // Dumped and loaded back, unset corners included.
  config::MissionConfig again = c;
  const config::MissionConfig back = config::loadMissionConfig(write(config::missionConfigSection(again).dump()));
  EXPECT_EQ(back.world.box_min, c.world.box_min);
  EXPECT_EQ(back.world.up_axis, sim_world::UpAxis::PlusY);
  config::MissionConfig defaults;
  EXPECT_FALSE(config::loadMissionConfig(write(config::missionConfigSection(defaults).dump())).world.home);
  // Bad values name the key and the value.
  EXPECT_NE(rejection("world:\n  up_axis: w\n").find("world.up_axis: expected one of +z, z, -z, +y, y, -y, +x, x, -x, got \"w\""),
            std::string::npos);
  EXPECT_NE(rejection("world:\n  scale: 0\n").find("world.scale: must be > 0, got 0"), std::string::npos);
  EXPECT_NE(rejection("world:\n  scale: -1\n").find("world.scale: must be > 0, got -1"), std::string::npos);
  EXPECT_NE(rejection("world:\n  box_min_m: [0, 0, 0]\n  box_max_m: [10, 10, 3]\n  home_m: [20, 5, 0]\n")
                .find("world: home_m (20, 5, 0) lies outside the box box_min_m (0, 0, 0) - box_max_m (10, 10, 3)"),
            std::string::npos);
  EXPECT_NE(rejection("world:\n  box_max_m: [10, 10, 3]\n").find("world: box_max_m is given without box_min_m"),
            std::string::npos);
}

TEST_F(ConfigFile, ADepthCameraPresetSetsTheOpticsOfAnIndoorPlannersCamera) {
  const config::MissionConfig c =
      config::loadMissionConfig(write("sensors:\n  depth_camera:\n    preset: indoor_80x60\n    rate_hz: 10\n"));
  EXPECT_EQ(c.camera_preset, sim_world::DepthCameraPreset::Indoor80x60);
  EXPECT_EQ(c.camera.hfov_deg, 80.0);
  EXPECT_EQ(c.camera.vfov_deg, 60.0);
  EXPECT_EQ(c.camera.max_range, 4.5);
  EXPECT_EQ(c.camera.rate_hz, 10.0) << "what the preset does not set is kept";
  const config::MissionConfig d = config::loadMissionConfig(write("sensors:\n  depth_camera:\n    preset: indoor_90x74\n"));
  EXPECT_EQ(d.camera.hfov_deg, 90.0);
  EXPECT_NEAR(d.camera.vfov_deg, 73.74, 0.01);
  EXPECT_EQ(d.camera.max_range, 5.0);
  // A dump with the preset's values loads back; a key set otherwise beside the preset is refused.
  config::MissionConfig again = c;
  EXPECT_EQ(config::loadMissionConfig(write(config::missionConfigSection(again).dump())).camera.hfov_deg, 80.0);
  EXPECT_NE(rejection("sensors:\n  depth_camera:\n    preset: indoor_80x60\n    max_range_m: 8\n")
                .find("sensors.depth_camera: max_range_m (8) is set beside preset, which sets it to 4.5"),
            std::string::npos);
}

// Keys that carry a unit name it (issue 30): the dumped YAML puts the unit in brackets at the end
// of each key's comment, and the key must end in that unit's suffix.
TEST(MissionConfig, EveryKeyWithAUnitNamesIt) {
  const std::map<std::string, std::string> suffix = {
      {"m", "_m"},          {"s", "_s"},          {"ms", "_ms"},        {"deg", "_deg"},
      {"rad", "_rad"},      {"m/s", "_mps"},      {"m/s^2", "_mps2"},   {"rad/s", "_radps"},
      {"Hz", "_hz"},        {"1/s", "_per_s"},    {"1/s^2", "_per_s2"}, {"1/m", "_per_m"},
      {"1/m^2", "_per_m2"}};
  const std::regex unit(R"(\[([^\]]+)\](, [^\[]*)?$)");
  std::istringstream yaml(config::defaultMissionConfigYaml());
  std::string comment, line;
  int checked = 0;
  while (std::getline(yaml, line)) {
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) {
      comment = line.substr(hash);
      continue;
    }
    std::smatch m;
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos || !std::regex_search(comment, m, unit)) {
      comment.clear();
      continue;
    }
    const std::string key = line.substr(line.find_first_not_of(' '), colon - line.find_first_not_of(' '));
    const auto known = suffix.find(m[1].str());
    if (known != suffix.end()) {
      ++checked;
      EXPECT_TRUE(key.size() > known->second.size() &&
                  key.compare(key.size() - known->second.size(), known->second.size(), known->second) == 0)
          << key << " is in " << m[1] << " but does not end in " << known->second;
    }
    comment.clear();
  }
  EXPECT_GT(checked, 60);  // the parser found the keys (a format change would find none)
}

TEST_F(ConfigFile, OldKeyNamesLoadWithADeprecationNamingTheNewKey) {
  config::MissionConfig c;
  config::ConfigSection root = config::missionConfigSection(c);
  root.loadFile(write("planning:\n  flight:\n    vmax: 3.5\nvehicle:\n  safety_margin: 0.4\n"));
  EXPECT_DOUBLE_EQ(c.planning.limits.vmax, 3.5);
  EXPECT_DOUBLE_EQ(c.vehicle.safety_margin, 0.4);
  ASSERT_EQ(root.deprecations().size(), 2u);
  EXPECT_NE(root.deprecations()[0].find("mission.yaml:3: planning.flight.vmax is deprecated: use planning.flight.vmax_mps"),
            std::string::npos)
      << root.deprecations()[0];
  EXPECT_NE(root.deprecations()[1].find("vehicle.safety_margin is deprecated: use vehicle.safety_margin_m"),
            std::string::npos)
      << root.deprecations()[1];
  root.loadFile(write("planning:\n  flight:\n    vmax_mps: 3\n"));
  EXPECT_TRUE(root.deprecations().empty());
}

TEST_F(ConfigFile, AKeyGivenByItsOldAndItsNewNameIsAnError) {
  EXPECT_NE(rejection("vehicle:\n  safety_margin: 0.4\n  safety_margin_m: 0.5\n")
                .find("vehicle.safety_margin_m: given twice (as safety_margin and safety_margin_m)"),
            std::string::npos)
      << rejection("vehicle:\n  safety_margin: 0.4\n  safety_margin_m: 0.5\n");
}

TEST(MissionConfig, TheRunSeedSeedsTheSimulationAndThePlanner) {
  config::MissionConfig c;
  c.mission.seed = 7;
  const config::MissionConfig run = config::withRunSeed(c);
  EXPECT_EQ(run.particle.simulation.seed, 7u);
  EXPECT_EQ(run.planning.seed, 7u);
  EXPECT_EQ(run.coverage.seed, c.coverage.seed);  // every seed measured alike
}

TEST(BenchConfigs, TheSurveyPlansHaveAStepBudgetAndTheDenseOneTenMillionColliders) {
  const fs::path dir = NBV_BENCH_CONFIG_DIR;
  for (const char* name : {"plan_survey.yaml", "plan_survey_dense.yaml"}) {
    const config::MissionConfig c = config::loadMissionConfig(dir / name);
    EXPECT_EQ(c.particle.simulation.max_steps, 200u) << name;
    EXPECT_DOUBLE_EQ(c.particle.simulation.max_time_ms, 0.0) << name;
    EXPECT_EQ(c.mission.batteries, 4) << name;
  }
  EXPECT_FLOAT_EQ(config::loadMissionConfig(dir / "plan_survey_dense.yaml").particle.simulation.collider_min_distance, 0.12F);
}
