#include "report/report.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "file_formats/atomic_file.hpp"
#include "report_page.hpp"

namespace report {
namespace {

using nlohmann::json;

/// Millimetres are plenty on screen and keep the page small ("1.234", not 17 digits).
double rounded(float v) { return std::round(static_cast<double>(v) * 1000.0) / 1000.0; }

bool finite(const Eigen::Vector3f& p) { return p.allFinite(); }

/// Indices of `keep` elements spread evenly over `n` (all of them when n <= keep), so a
/// thinned scan keeps its shape instead of losing its end.
std::vector<std::size_t> evenSample(std::size_t n, std::size_t keep) {
  std::vector<std::size_t> idx;
  const std::size_t m = std::min(n, keep);
  idx.reserve(m);
  for (std::size_t i = 0; i < m; ++i) idx.push_back(static_cast<std::size_t>(
      static_cast<unsigned long long>(i) * n / m));
  return idx;
}

/// Flat [x, y, z, ...] of the finite points, thinned to at most `keep`.
json flatCloud(const std::vector<Eigen::Vector3f>& points, std::size_t keep) {
  json flat = json::array();
  for (const Eigen::Vector3f& p : evenSampleOf(points, keep))
    for (int k = 0; k < 3; ++k) flat.push_back(rounded(p[k]));
  return flat;
}

bool isPoint(const json& j) {
  return j.is_array() && j.size() == 3 &&
         std::all_of(j.begin(), j.end(), [](const json& c) { return c.is_number(); });
}

json checkedNbvs(const json& in) {
  const json& list = in.is_object() && in.contains("nbvs") ? in.at("nbvs") : in;
  if (list.is_null()) return json::array();
  if (!list.is_array()) throw std::invalid_argument("report: nbvs must be an array of NBVs");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const json& n = list[i];
    const std::string where = "report: nbvs[" + std::to_string(i) + "]";
    if (!n.is_object() || !n.contains("view") || !n["view"].is_object() ||
        !isPoint(n["view"].value("position", json())))
      throw std::invalid_argument(where + ".view.position must be [x, y, z]");
    if (!n.value("rank", json()).is_number()) throw std::invalid_argument(where + ".rank missing");
    if (!n.value("gain", json()).is_number()) throw std::invalid_argument(where + ".gain missing");
    if (n.contains("gap") && !isPoint(n["gap"]))
      throw std::invalid_argument(where + ".gap must be [x, y, z]");
  }
  return list;
}

void checkWaypoints(const json& wps, const std::string& where) {
  if (!wps.is_array()) throw std::invalid_argument("report: " + where + " must be an array of waypoints");
  for (std::size_t i = 0; i < wps.size(); ++i)
    if (!wps[i].is_object() || !isPoint(wps[i].value("position", json())))
      throw std::invalid_argument("report: " + where + "[" + std::to_string(i) + "].position must be [x, y, z]");
}

json checkedRoute(const json& route) {
  if (route.is_null()) return nullptr;
  if (!route.is_object() || !route.value("waypoints", json()).is_array())
    throw std::invalid_argument("report: route must be route.json's object with \"waypoints\"");
  checkWaypoints(route["waypoints"], "route.waypoints");
  if (route.contains("sorties")) {
    const json& sorties = route["sorties"];
    if (!sorties.is_array()) throw std::invalid_argument("report: route.sorties must be an array");
    for (std::size_t k = 0; k < sorties.size(); ++k)
      checkWaypoints(sorties[k].is_object() ? sorties[k].value("waypoints", json()) : json(),
                     "route.sorties[" + std::to_string(k) + "].waypoints");
  }
  return route;
}

json gainPayload(const ReportData& data, std::size_t keep) {
  std::vector<GainCell> cells;
  std::copy_if(data.gain.begin(), data.gain.end(), std::back_inserter(cells),
               [](const GainCell& c) { return c.centre.allFinite() && std::isfinite(c.count) && c.count > 0; });
  // The display keeps the most promising cells: those are what the NBVs come from.
  const std::size_t m = std::min(cells.size(), keep);
  std::partial_sort(cells.begin(), cells.begin() + static_cast<std::ptrdiff_t>(m), cells.end(),
                    [](const GainCell& a, const GainCell& b) { return a.count > b.count; });
  json list = json::array();
  for (std::size_t i = 0; i < m; ++i) {
    const auto& c = cells[i];
    list.push_back({rounded(c.centre.x()), rounded(c.centre.y()), rounded(c.centre.z()), c.count});
  }
  return {{"cell_size", data.gainCellSize > 0 ? data.gainCellSize : 1.0F}, {"cells", list}};
}

json trajectoryPayload(const std::vector<Eigen::Vector4f>& states, std::size_t keep) {
  std::vector<Eigen::Vector4f> valid;
  std::copy_if(states.begin(), states.end(), std::back_inserter(valid),
               [](const Eigen::Vector4f& s) { return s.allFinite(); });
  json out = json::array();
  auto idx = evenSample(valid.size(), keep);
  if (!idx.empty() && idx.back() != valid.size() - 1) idx.back() = valid.size() - 1;  // end where it ended
  for (std::size_t i : idx)
    out.push_back({rounded(valid[i][0]), rounded(valid[i][1]), rounded(valid[i][2]), rounded(valid[i][3])});
  return out;
}

json truthPayload(const ReportData& data, std::size_t maxTriangles) {
  if (data.truthTriangles.empty() || data.truthVertices.empty()) return nullptr;
  if (data.truthTriangles.size() > maxTriangles) {
    spdlog::info("report: ground truth has {} triangles (> {}), left out of the page",
                 data.truthTriangles.size(), maxTriangles);
    return nullptr;
  }
  const auto n = static_cast<int>(data.truthVertices.size());
  json vertices = json::array(), triangles = json::array();
  for (const auto& v : data.truthVertices)
    for (int k = 0; k < 3; ++k) vertices.push_back(v.allFinite() ? rounded(v[k]) : 0.0);
  for (std::size_t t = 0; t < data.truthTriangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int i = data.truthTriangles[t][k];
      if (i < 0 || i >= n)
        throw std::invalid_argument("report: truthTriangles[" + std::to_string(t) + "] index " +
                                    std::to_string(i) + " outside the " + std::to_string(n) + " vertices");
      triangles.push_back(i);
    }
  return {{"vertices", vertices}, {"triangles", triangles}};
}

/// Bench runs as a flat list; a whole `nbv bench --json` object lends its backend to its runs.
json benchRuns(const json& bench) {
  json out = json::array();
  auto addRun = [&](const json& run, const json& backend) {
    if (!run.is_object()) throw std::invalid_argument("report: bench runs must be objects");
    json r = run;
    if (!r.contains("backend")) r["backend"] = backend.is_string() ? backend : json("?");
    out.push_back(r);
  };
  if (bench.is_null()) return out;
  if (!bench.is_array()) throw std::invalid_argument("report: bench must be an array");
  for (const json& b : bench) {
    if (b.is_object() && b.contains("runs") && b["runs"].is_array())
      for (const json& r : b["runs"]) addRun(r, b.value("backend", json()));
    else
      addRun(b, json());
  }
  return out;
}

/// JSON inside <script>: '<', '>' and '&' as \u escapes, so no string can close the tag.
std::string scriptSafe(const json& payload) {
  const std::string text = payload.dump(-1, ' ', false, json::error_handler_t::replace);
  std::string out;
  out.reserve(text.size() + text.size() / 64);
  for (char c : text) {
    switch (c) {
      case '<': out += "\\u003c"; break;
      case '>': out += "\\u003e"; break;
      case '&': out += "\\u0026"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

std::vector<Eigen::Vector3f> evenSampleOf(const std::vector<Eigen::Vector3f>& points, std::size_t keep) {
  const std::size_t valid = static_cast<std::size_t>(std::count_if(points.begin(), points.end(), finite));
  const std::vector<std::size_t> wanted = evenSample(valid, keep);  // ranks among the finite points, ascending
  std::vector<Eigen::Vector3f> out;
  out.reserve(wanted.size());
  std::size_t rank = 0;
  for (const Eigen::Vector3f& p : points) {
    if (out.size() == wanted.size()) break;
    if (!finite(p)) continue;
    if (rank++ == wanted[out.size()]) out.push_back(p);
  }
  return out;
}

json reportPayload(const ReportData& data, const ReportOptions& options) {
  if (!data.coverage.is_null() && !data.coverage.is_array())
    throw std::invalid_argument("report: coverage must be an array of {planner, points}");
  json p = {
      {"title", data.title},
      {"run", data.run.is_null() ? json::object() : data.run},
      {"cloud", flatCloud(data.cloud, options.maxCloudPoints)},
      {"colliders", flatCloud(data.colliders, options.maxColliders)},
      {"particles", flatCloud(data.particles, options.maxParticles)},
      {"gain", gainPayload(data, options.maxGainCells)},
      {"nbvs", checkedNbvs(data.nbvs)},
      {"route", checkedRoute(data.route)},
      {"trajectory", trajectoryPayload(data.trajectory, options.maxTrajectoryStates)},
      {"ground_truth", truthPayload(data, options.maxTruthTriangles)},
      {"coverage", data.coverage.is_null() ? json::array() : data.coverage},
      {"bench", benchRuns(data.bench)},
      {"counts",
       {{"cloud", data.cloudPoints > 0 ? data.cloudPoints : data.cloud.size()},
        {"colliders", data.colliderPoints > 0 ? data.colliderPoints : data.colliders.size()},
        {"particles", data.particles.size()},
        {"gain_cells", data.gain.size()},
        {"trajectory", data.trajectory.size()}}},
  };
  return p;
}

std::string detail::renderPage(const json& payload) {
  std::string page;
  const std::string body = scriptSafe(payload);
  page.reserve(detail::kReportPageHead.size() + body.size() + detail::kReportPageTail.size());
  page.append(detail::kReportPageHead).append(body).append(detail::kReportPageTail);
  return page;
}

std::string renderReport(const ReportData& data, const ReportOptions& options) {
  return detail::renderPage(reportPayload(data, options));
}

std::filesystem::path writeReport(const std::filesystem::path& dir, const ReportData& data,
                                  const ReportOptions& options) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("report: cannot create " + dir.string() + ": " + ec.message());
  const auto path = dir / "report.html";
  file_formats::writeFileAtomically(path, renderReport(data, options));
  return path;
}

}  // namespace report
