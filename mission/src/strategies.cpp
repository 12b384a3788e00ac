#include "mission/strategies.hpp"

#include <stdexcept>

#include "frontier_strategy.hpp"

namespace mission {

std::unique_ptr<ExplorationStrategy> makeParticleStrategy(const config::MissionConfig& config,
                                                          const Eigen::AlignedBox3d& box);
std::unique_ptr<ExplorationStrategy> makeNbvpStrategy(const config::MissionConfig& config);
std::unique_ptr<ExplorationStrategy> makeFuelStrategy(const config::MissionConfig& config);

std::unique_ptr<ExplorationStrategy> makeStrategy(const std::string& planner,
                                                  const config::MissionConfig& config,
                                                  const Eigen::AlignedBox3d& box) {
  if (planner == "particle") return makeParticleStrategy(config, box);
  if (planner == "frontier") return std::make_unique<FrontierStrategy>(config.frontier, config.planning);
  if (planner == "nbvp") return makeNbvpStrategy(config);
  if (planner == "fuel") return makeFuelStrategy(config);
  throw std::invalid_argument("unknown planner \"" + planner +
                              "\": expected particle, fuel, frontier or nbvp");
}

}  // namespace mission
