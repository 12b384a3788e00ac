#pragma once
#include <string>
#include <vector>

namespace sim_world {

/// An embedded procedural world: its name (as given to `--world`) and what it exercises.
struct WorldEntry {
  std::string name;
  std::string description;
};

/// The embedded worlds, the default of `nbv explore` first.
const std::vector<WorldEntry>& catalog();

/// The name `nbv explore` uses when no world is given.
const std::string& defaultWorldName();

}  // namespace sim_world
