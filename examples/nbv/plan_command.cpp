#include <memory>
#include <string>

#include "commands.hpp"

namespace nbv_cli {

namespace {
struct PlanOptions {
  std::string cloud;
  std::string bbox;
  std::string start;
  std::string origin;
  std::string out = "out/plan";
};
}  // namespace

Command addPlan(CLI::App& app) {
  auto opt = std::make_shared<PlanOptions>();
  app.add_option("--cloud", opt->cloud, "point cloud (.pcd, .ply, .xyz, .csv)")->required();
  app.add_option("--bbox", opt->bbox, "xmin,ymin,zmin,xmax,ymax,zmax in m");
  app.add_option("--start", opt->start, "vehicle start x,y,z in m");
  app.add_option("--origin", opt->origin, "geodetic origin lat,lon,alt (WGS-84)");
  app.add_option("--out", opt->out, "output folder");
  return [opt] { return notAvailableYet("plan"); };
}

}  // namespace nbv_cli
