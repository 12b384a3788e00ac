#include "planning/route_json.hpp"

#include <nlohmann/json.hpp>

#include "file_formats/atomic_file.hpp"

namespace planning {

namespace {

const char* kindName(mapping::VehicleShape::Kind k) {
  switch (k) {
    case mapping::VehicleShape::Kind::Sphere: return "sphere";
    case mapping::VehicleShape::Kind::Box: return "box";
    case mapping::VehicleShape::Kind::Cylinder: return "cylinder";
  }
  return "?";
}

nlohmann::json vec(const Eigen::Vector3f& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

std::string routeToJson(const RoutePlan& plan, const mapping::VehicleShape& vehicle) {
  using nlohmann::json;
  json j;
  j["vehicle"] = {{"shape", kindName(vehicle.kind)},
                  {"radius", vehicle.boundingRadius()},
                  {"size", {vehicle.size.x(), vehicle.size.y(), vehicle.size.z()}},
                  {"safety_margin", vehicle.safety_margin}};
  json wps = json::array();
  for (const Waypoint& w : plan.route.waypoints) {
    wps.push_back({{"position", {w.position.x(), w.position.y(), w.position.z()}},
                   {"yaw", w.yaw},
                   {"t", w.t},
                   {"nbv", w.nbv_rank ? json(*w.nbv_rank) : json(nullptr)}});
  }
  j["waypoints"] = std::move(wps);
  j["flight_time_s"] = plan.route.flight_time_s;
  j["length_m"] = plan.route.length_m;
  j["order"] = plan.order;
  json dropped = json::array();
  for (const DroppedNbv& d : plan.dropped) dropped.push_back({{"rank", d.rank}, {"reason", d.reason}});
  j["dropped"] = std::move(dropped);
  const auto& t = plan.timings;
  j["timings_ms"] = {{"goals", t.goals_ms}, {"paths", t.paths_ms}, {"order", t.order_ms},
                     {"trajectory", t.trajectory_ms}, {"total", t.total_ms}};
  return j.dump(2);
}

void writeRouteJson(const std::string& path, const RoutePlan& plan, const mapping::VehicleShape& vehicle) {
  file_formats::writeFileAtomically(path, routeToJson(plan, vehicle) + "\n");
}

nlohmann::json viewpointsJson(const std::vector<nbv::Viewpoint>& viewpoints) {
  nlohmann::json out = nlohmann::json::array();
  for (const nbv::Viewpoint& v : viewpoints) {
    out.push_back({{"rank", v.rank},
                   {"gain", v.gain},
                   {"normalized_gain", v.normalized_gain},
                   {"gap", vec(v.gap)},
                   {"view", {{"position", vec(v.view_position)}, {"yaw", v.yaw}}}});
  }
  return out;
}

}  // namespace planning
