#include "sim_world/catalog.hpp"

namespace sim_world {

const std::vector<WorldEntry>& catalog() {
  static const std::vector<WorldEntry> entries = {
      {"urban", "urban block: buildings of varied height, courtyards, arcades, narrow alleys", false, ""},
      {"bridge", "bridge over a valley: open space under a deck, piers", false, ""},
      {"forest", "forest on rolling terrain: trunks and canopies, many small gaps", false, ""},
      {"industrial", "industrial site: tanks, pipe racks, scaffolding, a tower", false, ""},
      {"quarry", "quarry with a cliff, overhangs and a cave mouth", false, ""},
      {"office", "indoor office, 15 x 30 x 2 m (FALCON's office): rooms off a corridor, doors, desks, a ceiling",
       false, "bench/explore_indoor.yaml"},
      {"duplex", "indoor two-storey office, 20 x 20 x 4 m (FALCON's duplex): rooms on both, an atrium between",
       false, "bench/explore_indoor.yaml"},
      {"town",
       "survey scale, 512 x 512 x 48 m: a town of 36 m blocks (courtyards, towers, arcades, canopies, "
       "parks) at a forest edge",
       true, "bench/explore_town.yaml"},
      {"fuel_bridge", "FUEL's Bridge scene, 10 x 20 x 5 m: a deck on piers over crates", false,
       "bench/explore_fuel.yaml"},
      {"fuel_maze", "FUEL's Large Maze, 20 x 80 x 3 m: corridors 4 m wide, walls to the top", false,
       "bench/explore_fuel.yaml"},
  };
  return entries;
}

const WorldEntry* findWorld(const std::string& name) {
  for (const WorldEntry& w : catalog())
    if (w.name == name) return &w;
  return nullptr;
}

const std::string& defaultWorldName() { return catalog().front().name; }

}  // namespace sim_world
