#include <cstdio>

#include "commands.hpp"
#include "sim_world/catalog.hpp"

namespace nbv_cli {

Command addWorlds(CLI::App& app) {
  return [] {
    for (const auto& w : sim_world::catalog()) {
      std::printf("%-12s %s\n", w.name.c_str(), w.description.c_str());
    }
    return 0;
  };
}

}  // namespace nbv_cli
