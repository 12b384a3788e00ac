#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace report {

/// One information-gain cell: its centre and the particles that slipped through a gap
/// after their last contact in it (the paper's score).
struct GainCell {
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  float count = 0.0F;
};

/// Everything a report page shows. The module results come in as JSON in the shapes of
/// their files (nbvs.json, route.json, summary.json, nbv bench --json), so the report does
/// not depend on the other modules' types. Every part is optional: an empty part is left
/// out of the page.
struct ReportData {
  std::string title;                         ///< e.g. "explore · urban · particle · seed 1"
  nlohmann::json run = nlohmann::json::object();  ///< figures for the side panel (summary.json)
  std::vector<Eigen::Vector3f> cloud;        ///< the raw point cloud [m]
  std::vector<Eigen::Vector3f> colliders;    ///< the collider cloud the particles hit [m]
  std::vector<Eigen::Vector3f> particles;    ///< a sample of particle positions [m]
  /// Sizes of cloud and colliders before the caller thinned them (evenSampleOf) for the page;
  /// 0: the vectors' own. A survey-scale cloud (10^8 points) is not copied whole to be drawn.
  std::size_t cloudPoints = 0, colliderPoints = 0;
  float gainCellSize = 0.0F;                 ///< edge of a gain cell [m]; 0: 1 m
  std::vector<GainCell> gain;                ///< the information-gain grid (non-zero cells)
  nlohmann::json nbvs = nlohmann::json::array();  ///< nbvs.json's "nbvs" (or the whole file)
  nlohmann::json route;                      ///< route.json (null: none)
  std::vector<Eigen::Vector4f> trajectory;   ///< flown states [t s, x, y, z m]
  std::vector<Eigen::Vector3f> truthVertices;   ///< the world's ground-truth mesh [m]
  std::vector<Eigen::Vector3i> truthTriangles;  ///< vertex indices, three per triangle
  /// Coverage over mission time, one entry per planner:
  /// [{"planner": name, "points": [{"t": s, "surface": f, "volume": f}, ...]}].
  nlohmann::json coverage = nlohmann::json::array();
  /// Benchmark runs for the paper's Fig. 8:
  /// [{"backend": "cpu"|"cuda", "particles": N, "colliders": M, "ms_per_step": x}, ...].
  nlohmann::json bench = nlohmann::json::array();
};

/// How much the page shows; large clouds are thinned evenly for display.
struct ReportOptions {
  std::size_t maxCloudPoints = 200000;     ///< points of the cloud drawn (the rest dropped evenly)
  std::size_t maxColliders = 100000;       ///< collider points drawn
  std::size_t maxParticles = 20000;        ///< particle sample drawn
  std::size_t maxGainCells = 50000;        ///< highest-gain cells drawn
  std::size_t maxTruthTriangles = 300000;  ///< above this the ground truth is left out
  std::size_t maxTrajectoryStates = 20000; ///< flown states drawn
};

/// At most `keep` of the finite points, spread evenly over them in order (all of them when
/// there are no more): what the page draws of a cloud. Reads `points` without copying it.
std::vector<Eigen::Vector3f> evenSampleOf(const std::vector<Eigen::Vector3f>& points, std::size_t keep);

/// The data the page reads, as embedded in it and as the live view serves it: clouds as
/// flat [x, y, z, ...] arrays rounded to millimetres, non-finite points dropped, and
/// `counts` holding each part's size before thinning.
/// Throws std::invalid_argument naming the field when a part is malformed (an NBV without
/// view.position, a triangle index out of range).
nlohmann::json reportPayload(const ReportData& data, const ReportOptions& options = {});

/// The self-contained page (three.js and the viewer inlined, no network at view time).
std::string renderReport(const ReportData& data, const ReportOptions& options = {});

/// Writes `dir/report.html` atomically (creating `dir`); returns its path.
/// Throws std::runtime_error naming the path when it cannot be written.
std::filesystem::path writeReport(const std::filesystem::path& dir, const ReportData& data,
                                  const ReportOptions& options = {});

/// Headless Chromium when it is installed ($NBV_CHROMIUM, then chromium on PATH).
std::optional<std::filesystem::path> findChromium();

/// Renders the page's key figures (3-D view and charts, no side panel) to a PNG with
/// headless Chromium. Returns false, with a warning in the log, when Chromium is not
/// installed; throws std::runtime_error naming the file when Chromium fails.
bool writeReportPng(const std::filesystem::path& html, const std::filesystem::path& png,
                    int width = 1600, int height = 1000);

}  // namespace report
