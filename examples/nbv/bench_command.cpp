#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"

namespace nbv_cli {

namespace {
struct BenchOptions {
  std::string backend = "auto";
  std::vector<int> particles;
  std::vector<int> colliders;
  int steps = 100;
  std::string json;
};
}  // namespace

Command addBench(CLI::App& app) {
  auto opt = std::make_shared<BenchOptions>();
  app.add_option("--backend", opt->backend)->check(CLI::IsMember({"auto", "cpu", "cuda"}));
  app.add_option("--particles", opt->particles, "particle counts")->delimiter(',');
  app.add_option("--colliders", opt->colliders, "collider counts")->delimiter(',');
  app.add_option("--steps", opt->steps, "steps per run")->check(CLI::PositiveNumber);
  app.add_option("--json", opt->json, "write the results to this file");
  return [opt] { return notAvailableYet("bench"); };
}

}  // namespace nbv_cli
