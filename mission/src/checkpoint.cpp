#include "mission/checkpoint.hpp"

#include <fstream>
#include <regex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "mapping/cloud_io.hpp"
#include "file_formats/atomic_file.hpp"
#include "mission/explore_outputs.hpp"

namespace mission {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path folder(const fs::path& dir) { return dir / "checkpoint"; }
fs::path stateFile(const fs::path& dir, int n) { return folder(dir) / ("state-" + std::to_string(n) + ".json"); }
fs::path mapFile(const fs::path& dir, int n) { return folder(dir) / ("map-" + std::to_string(n) + ".bt"); }
fs::path cloudFile(const fs::path& dir, int n) { return folder(dir) / ("cloud-" + std::to_string(n) + ".pcd"); }

json snapshotJson(const MissionSnapshot& s) {
  const MissionResult& r = s.result;
  json coverage = json::array(), trajectory = json::array();
  for (const CoverageSample& c : r.coverage.samples()) coverage.push_back({c.t, c.surface, c.volume, c.flight_t});
  for (const sim_world::Pose& p : r.trajectory) {
    trajectory.push_back({p.t, p.position.x(), p.position.y(), p.position.z(), p.yaw});
  }
  return {{"planner", r.planner}, {"world", r.world}, {"seed", r.seed},
          {"path_length_m", r.path_length_m}, {"rounds", r.rounds}, {"replans", r.replans},
          {"replans_asked", r.replans_asked},
          {"route_joins", r.route_joins},
          {"rounds_planned_ahead", r.rounds_planned_ahead}, {"rounds_discarded", r.rounds_discarded},
          {"collisions", r.collisions}, {"time_s", r.time_s}, {"compute_ms", r.compute_ms},
          {"upkeep_ms", r.upkeep_ms}, {"round_ms", r.round_ms}, {"round_t", r.round_t}, {"round_map_nodes", r.round_map_nodes}, {"rounds_by_goal", r.rounds_by_goal}, {"coverage", coverage}, {"trajectory", trajectory},
          {"sorties", r.sorties},
          {"covered", s.covered}, {"empty_rounds", s.empty_rounds}};
}

MissionSnapshot snapshotFromJson(const json& j) {
  MissionSnapshot s;
  MissionResult& r = s.result;
  r.planner = j.at("planner").get<std::string>();
  r.world = j.at("world").get<std::string>();
  r.seed = j.at("seed").get<std::uint64_t>();
  r.path_length_m = j.at("path_length_m").get<double>();
  r.rounds = j.at("rounds").get<int>();
  r.replans = j.at("replans").get<int>();
  r.replans_asked = j.value("replans_asked", 0);  // checkpoints before FUEL's replanning have none
  r.route_joins = j.value("route_joins", 0);      // nor those before fly-through
  r.rounds_planned_ahead = j.at("rounds_planned_ahead").get<int>();
  r.rounds_discarded = j.at("rounds_discarded").get<int>();
  r.collisions = j.at("collisions").get<std::vector<Contact>>();
  r.time_s = j.at("time_s").get<std::map<std::string, double>>();
  r.compute_ms = j.at("compute_ms").get<std::map<std::string, double>>();
  r.upkeep_ms = j.at("upkeep_ms").get<std::map<std::string, double>>();
  r.round_ms = j.at("round_ms").get<std::vector<double>>();
  // Checkpoints written before the trace have none.
  r.round_t = j.value("round_t", std::vector<double>{});
  r.round_map_nodes = j.value("round_map_nodes", std::vector<std::size_t>{});
  r.rounds_by_goal = j.at("rounds_by_goal").get<std::map<std::string, int>>();
  for (const json& c : j.at("coverage")) {
    r.coverage.add({c.at(0).get<double>(), c.at(1).get<double>(), c.at(2).get<double>(), c.at(3).get<double>()});
  }
  r.sorties = j.at("sorties").get<std::vector<Sortie>>();
  if (r.sorties.empty() || !r.sorties.back().flying()) throw std::invalid_argument("no sortie is in flight");
  for (const json& p : j.at("trajectory")) {
    r.trajectory.push_back({Eigen::Vector3d(p.at(1).get<double>(), p.at(2).get<double>(), p.at(3).get<double>()),
                            p.at(4).get<double>(), p.at(0).get<double>()});
  }
  s.covered = j.at("covered").get<std::vector<std::uint32_t>>();
  s.empty_rounds = j.at("empty_rounds").get<int>();
  if (r.trajectory.empty()) throw std::invalid_argument("the trajectory is empty");
  return s;
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

void saveCheckpoint(const fs::path& dir, const RunIdentity& run, const MissionSnapshot& snapshot,
                    const ExplorationMission& mission) {
  fs::create_directories(folder(dir));
  const int n = snapshot.result.rounds;
  int previous = -1;
  if (fs::exists(folder(dir) / "latest")) previous = std::stoi(readFile(folder(dir) / "latest"));
  if (previous < 0) {
    config::MissionConfig config = mission.config();
    file_formats::writeFileAtomically(folder(dir) / "config.yaml", config::missionConfigSection(config).dump("nbv explore checkpoint"));
    file_formats::writeFileAtomically(folder(dir) / "run.json", json{{"world", run.world}, {"planner", run.planner}}.dump(2) + "\n");
  }
  mission.map().save(mapFile(dir, n).string());
  mapping::saveCloud(cloudFile(dir, n).string(), mission.cloud().points());
  file_formats::writeFileAtomically(stateFile(dir, n), snapshotJson(snapshot).dump() + "\n");
  file_formats::writeFileAtomically(folder(dir) / "latest", std::to_string(n) + "\n");
  if (previous >= 0 && previous != n) {
    for (const fs::path& old : {stateFile(dir, previous), mapFile(dir, previous), cloudFile(dir, previous)}) {
      fs::remove(old);
    }
  }
}

void removeInterruptedWrites(const fs::path& dir) {
  static const std::regex temporary(R"(.*\.tmp\.?[0-9]+.*)");
  for (const fs::path& d : {dir, folder(dir)}) {
    if (!fs::is_directory(d)) continue;
    for (const auto& entry : fs::directory_iterator(d)) {
      if (entry.is_regular_file() && std::regex_match(entry.path().filename().string(), temporary)) fs::remove(entry.path());
    }
  }
}

void removeCheckpoints(const fs::path& dir) { fs::remove_all(folder(dir)); }

LoadedCheckpoint loadCheckpoint(const fs::path& dir) {
  const fs::path latest = folder(dir) / "latest";
  if (!fs::exists(latest)) {
    throw std::runtime_error(latest.string() + ": no checkpoint here (was " + dir.string() +
                             " the --out of an `nbv explore` that ran past its first checkpoint?)");
  }
  int n = 0;
  try {
    n = std::stoi(readFile(latest));
  } catch (const std::logic_error&) {
    throw std::runtime_error(latest.string() + ": does not name a checkpoint number");
  }
  const auto parse = [](const fs::path& path) {
    try {
      return json::parse(readFile(path));
    } catch (const json::exception& e) {
      throw std::runtime_error(path.string() + ": " + e.what());
    }
  };
  const json run = parse(folder(dir) / "run.json");
  if (!run.is_object() || !run.contains("world") || !run["world"].is_string() || !run.contains("planner") ||
      !run["planner"].is_string()) {
    throw std::runtime_error((folder(dir) / "run.json").string() + ": needs the strings \"world\" and \"planner\"");
  }
  MissionSnapshot snapshot;
  try {
    snapshot = snapshotFromJson(parse(stateFile(dir, n)));
  } catch (const std::exception& e) {
    throw std::runtime_error(stateFile(dir, n).string() + ": " + e.what());
  }
  config::MissionConfig config = config::loadMissionConfig(folder(dir) / "config.yaml");
  mapping::OccupancyMap map = mapping::OccupancyMap::load(mapFile(dir, n).string(), config.map);
  std::vector<Eigen::Vector3f> cloud = mapping::loadCloud(cloudFile(dir, n).string()).points;
  return LoadedCheckpoint{{run.at("world").get<std::string>(), run.at("planner").get<std::string>()},
                          std::move(config), std::move(snapshot), std::move(map), std::move(cloud)};
}

}  // namespace mission
