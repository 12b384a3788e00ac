#include "sim_world/catalog.hpp"

namespace sim_world {

const std::vector<WorldEntry>& catalog() {
  static const std::vector<WorldEntry> entries = {
      {"urban", "urban block: buildings of varied height, courtyards, arcades, narrow alleys"},
      {"bridge", "bridge over a valley: open space under a deck, piers"},
      {"forest", "forest on rolling terrain: trunks and canopies, many small gaps"},
      {"industrial", "industrial site: tanks, pipe racks, scaffolding, a tower"},
      {"quarry", "quarry with a cliff, overhangs and a cave mouth"},
      {"fuel_bridge", "FUEL's Bridge scene, 10 x 20 x 5 m: a deck on piers over crates (bench/explore_fuel.yaml)"},
      {"fuel_maze", "FUEL's Large Maze, 20 x 80 x 3 m: corridors 4 m wide, walls to the top (bench/explore_fuel.yaml)"},
  };
  return entries;
}

const std::string& defaultWorldName() { return catalog().front().name; }

}  // namespace sim_world
