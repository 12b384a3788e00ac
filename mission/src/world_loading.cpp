#include "mission/world_loading.hpp"

#include <spdlog/spdlog.h>

#include <cctype>
#include <stdexcept>
#include <vector>

#include "mapping/cloud_io.hpp"
#include "sim_world/catalog.hpp"

namespace mission {

namespace {

/// One key of the section `world` set from text, as the YAML would set it.
void setKey(sim_world::WorldSettings& settings, const std::string& option, const std::string& yaml) {
  config::ConfigSection section;
  config::bindConfig(section, settings);
  section.loadText(yaml, option);
}

/// "a,b,c,d,e,f" as the YAML lists "a,b,c" and "d,e,f" (the binder checks the numbers).
std::vector<std::string> splitTriples(const std::string& option, const std::string& text, std::size_t triples) {
  std::vector<std::string> fields(1);
  for (char c : text) {
    if (c == ',') fields.emplace_back();
    else fields.back() += c;
  }
  if (fields.size() != 3 * triples)
    throw std::invalid_argument(option + " \"" + text + "\": expected " + std::to_string(3 * triples) +
                                " comma-separated numbers, got " + std::to_string(fields.size()));
  std::vector<std::string> out;
  for (std::size_t t = 0; t < triples; ++t) out.push_back(fields[3 * t] + "," + fields[3 * t + 1] + "," + fields[3 * t + 2]);
  return out;
}

/// The fields only a world file takes, named where `settings` differs from the defaults.
std::string fileOnlySettingGiven(const sim_world::WorldSettings& s) {
  const sim_world::WorldSettings d;
  if (s.up_axis != d.up_axis) return "up_axis";
  if (s.units != d.units) return "units";
  if (s.scale != d.scale) return "scale";
  if (s.box_min || s.box_max) return "box_min_m/box_max_m";
  if (s.box_margin_m != d.box_margin_m) return "box_margin_m";
  if (s.floor != d.floor) return "floor";
  if (s.cloud_voxel_m != d.cloud_voxel_m) return "cloud_voxel_m";
  return {};
}

}  // namespace

bool isEmbeddedWorld(const std::string& name) {
  return name.empty() || sim_world::findWorld(name) != nullptr;
}

bool applySidecar(const std::filesystem::path& world_file, sim_world::WorldSettings& settings) {
  const std::filesystem::path sidecar = sim_world::sidecarPath(world_file);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(sidecar, ec)) return false;
  config::ConfigSection section;
  config::bindConfig(section, settings);
  section.loadFile(sidecar);
  return true;
}

config::MissionConfig loadRunConfig(const std::string& world, const std::string& config_file) {
  config::MissionConfig run;
  if (!isEmbeddedWorld(world) && applySidecar(world, run.world))
    spdlog::info("world settings from {}", sim_world::sidecarPath(world).string());
  return config_file.empty() ? run : config::loadMissionConfig(config_file, std::move(run));
}

void applyWorldOptions(const WorldOptions& o, sim_world::WorldSettings& settings) {
  if (!o.up_axis.empty()) setKey(settings, "--up-axis", "up_axis: \"" + o.up_axis + "\"");
  if (!o.units.empty()) setKey(settings, "--units", "units: \"" + o.units + "\"");
  if (!o.scale.empty()) setKey(settings, "--scale", "scale: " + o.scale);
  if (!o.box.empty()) {
    const std::vector<std::string> corners = splitTriples("--box", o.box, 2);
    setKey(settings, "--box", "box_min_m: [" + corners[0] + "]\nbox_max_m: [" + corners[1] + "]");
  }
  if (!o.home.empty()) setKey(settings, "--home", "home_m: [" + splitTriples("--home", o.home, 1)[0] + "]");
  if (o.floor) settings.floor = true;
}

sim_world::World loadMissionWorld(const std::string& name_or_file, const config::MissionConfig& config) {
  const std::string name = name_or_file.empty() ? sim_world::defaultWorldName() : name_or_file;
  if (isEmbeddedWorld(name)) {
    if (const std::string key = fileOnlySettingGiven(config.world); !key.empty())
      throw std::invalid_argument("world." + key + " applies to world files; '" + name + "' is an embedded world");
    return sim_world::World::procedural(name, static_cast<unsigned>(config.mission.seed), config.world.home);
  }
  std::error_code ec;
  if (std::filesystem::path(name).extension().empty() && !std::filesystem::exists(name, ec)) {
    std::string names;
    for (const auto& entry : sim_world::catalog()) names += (names.empty() ? "" : ", ") + entry.name;
    throw std::invalid_argument("--world '" + name + "' is neither an embedded world (" + names + ") nor a world file");
  }
  std::string ext = std::filesystem::path(name).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".las" && ext != ".laz") return sim_world::World::fromFile(name, config.world);
  // sim_world reads no LAS: mapping's reader does (a georeferenced one is moved to its centre).
  config.world.validate();
  const mapping::LoadedCloud cloud = mapping::loadCloud(name);
  if (!cloud.shift.isZero())
    spdlog::info("world {}: its points are moved by -({:.3f}, {:.3f}, {:.3f}) (file coordinates of its centre); "
                 "world.box_min_m, box_max_m and home_m are in that frame",
                 name, cloud.shift.x(), cloud.shift.y(), cloud.shift.z());
  std::vector<Eigen::Vector3d> points;
  points.reserve(cloud.points.size());
  for (const Eigen::Vector3f& p : cloud.points) points.push_back(p.cast<double>());
  return sim_world::World::fromCloud(name, std::move(points), config.world, cloud.shift);
}

sim_world::StartParams startParams(const config::MissionConfig& config) {
  sim_world::StartParams p;
  p.vehicle_radius_m = config.vehicle.boundingRadius();
  p.safety_margin_m = config.vehicle.safety_margin;
  p.climb_m = config.mission.takeoff_altitude_m;
  p.free_bubble_radius_m = config.loop.free_bubble_radius_m;
  p.search_radius_m = config.world.home_search_radius_m;
  return p;
}

sim_world::Start checkedStart(const sim_world::World& world, const config::MissionConfig& config) {
  const Eigen::Vector3d& asked = world.homePosition();
  const sim_world::Start start = sim_world::freeStart(world, asked, startParams(config));
  if (start.moved_m > 0.0) {
    spdlog::warn("start: the home ({:.2f}, {:.2f}, {:.2f}) does not fit the vehicle; moved {:.2f} m to the nearest "
                 "free start ({:.2f}, {:.2f}, {:.2f})",
                 asked.x(), asked.y(), asked.z(), start.moved_m, start.home.x(), start.home.y(), start.home.z());
  }
  if (start.climb_top_bubble_m < config.loop.free_bubble_radius_m) {
    spdlog::info("start: the free bubble at the top of the climb is {:.2f} m, not loop.free_bubble_radius_m {:.2f} m: "
                 "a surface is that close",
                 start.climb_top_bubble_m, config.loop.free_bubble_radius_m);
  }
  return start;
}

}  // namespace mission
