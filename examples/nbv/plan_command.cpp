#include <spdlog/spdlog.h>

#include <memory>
#include <string>

#include "commands.hpp"
#include "flight_plan/flight_planning.hpp"
#include "config/mission_config.hpp"

namespace nbv_cli {

namespace {
struct PlanOptions {
  std::string cloud;
  std::string bbox;
  std::string start;
  std::string origin;
  std::string crs;
  std::string bbox_crs = "file";
  std::string config;
  std::string backend = "auto";
  std::string out = "out/plan";
};

}  // namespace

Command addPlan(CLI::App& app) {
  auto opt = std::make_shared<PlanOptions>();
  app.add_option("--cloud", opt->cloud,
                 "point cloud (.pcd, .ply, .xyz, .txt, .csv, .las, .laz): local metres, or in the CRS its LAS "
                 "header or --crs names")
      ->required();
  CLI::Option* crs = app.add_option("--crs", opt->crs,
                 "the cloud's CRS as PROJ reads it (EPSG:28992, EPSG:2260+6360, WKT), for any format, "
                 "over a LAS header's; places the cloud on the earth (no --origin needed)");
  app.add_option("--bbox", opt->bbox,
                 "xmin,ymin,zmin,xmax,ymax,zmax in the --bbox-crs frame (default: the cloud's bounds, 2 m "
                 "wider and lower, 15 m of headroom)");
  app.add_option("--start", opt->start,
                 "route start and end x,y,z in the --bbox-crs frame, in the air above home (default: above "
                 "the box's minimum corner at mission.takeoff_altitude_m over the ground)");
  app.add_option("--bbox-crs", opt->bbox_crs,
                 "frame of --bbox and --start: file (the cloud's coordinates, its CRS's where it has one) or "
                 "local (the outputs' ENU frame)");
  app.add_option("--origin", opt->origin,
                 "geodetic position lat,lon,alt (WGS-84, alt above mean sea level) of the file's point "
                 "0,0,0, for a cloud without a CRS; without either no flight-controller missions are written");
  CLI::Option* backend = app.add_option("--backend", opt->backend, "particle backend")
                             ->check(CLI::IsMember({"auto", "cpu", "cuda"}));
  app.add_option("--config", opt->config, "mission YAML (see `nbv explore --print-config`)");
  app.add_option("--out", opt->out, "output folder");
  return [opt, backend, crs] {
    flight_plan::PlanRequest request;
    request.cloud = opt->cloud;
    request.config = opt->config.empty() ? config::MissionConfig{} : config::loadMissionConfig(opt->config);
    if (backend->count() > 0) request.config.particle.backend = parseBackend(opt->backend);
    if (!opt->bbox.empty()) request.box = flight_plan::parseBox(opt->bbox);
    if (!opt->start.empty()) request.start = flight_plan::parsePosition(opt->start);
    if (!opt->origin.empty()) request.origin = flight_plan::parseGeodeticOrigin(opt->origin);
    if (crs->count() > 0) {
      if (opt->crs.empty()) throw std::invalid_argument("--crs: empty (expected a CRS PROJ reads, e.g. EPSG:28992)");
      request.crs = opt->crs;
    }
    request.input_frame = flight_plan::parseInputFrame(opt->bbox_crs);

    const flight_plan::PlannedFlight flight = flight_plan::planFlight(request);
    flight_plan::writePlanOutputs(opt->out, flight, request);
    spdlog::info("plan: {} of {} NBVs flown ({} dropped), flight {:.0f} s of a {:.0f} s budget, "
                 "{:.0f} m; outputs in {}{}",
                 flight.route.order.size(), flight.nbvs.viewpoints.size(), flight.dropped.size(),
                 flight.flight_time_s, request.config.mission.flight_time_budget_s,
                 flight.route.route.length_m, opt->out,
                 flight.placed() ? "" : " (not placed on the earth: no flight-controller missions)");
    return 0;
  };
}

}  // namespace nbv_cli
