#pragma once
#include <string>
#include <vector>

namespace sim_world {

/// An embedded procedural world: its name (as given to `--world`) and what it exercises.
struct WorldEntry {
  std::string name;
  std::string description;
  /// Larger than the paper's 64 x 64 x 32 m box (a survey of several batteries): left out of
  /// the planner tables' default world list (scripts/explore-bench.sh).
  bool survey_scale = false;
  /// The mission preset the world's benchmark flies (a vehicle and sensor that fit it, e.g.
  /// indoors); empty: the default mission.
  std::string preset;
};

/// The embedded world of that name, or none.
const WorldEntry* findWorld(const std::string& name);

/// The embedded worlds, the default of `nbv explore` first.
const std::vector<WorldEntry>& catalog();

/// The name `nbv explore` uses when no world is given.
const std::string& defaultWorldName();

}  // namespace sim_world
