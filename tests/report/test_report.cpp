// Eigen (through report.hpp) before httplib.h: a header httplib pulls in defines macros
// that break Eigen's templates when it comes first.
#include "report/live_view.hpp"
#include "report/progress.hpp"
#include "report/report.hpp"

#include <gtest/gtest.h>
#include <httplib.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The JSON embedded in a page, parsed back.
json embedded(const std::string& page) {
  const std::string open = R"(<script id="nbv-data" type="application/json">)";
  const auto a = page.find(open);
  const auto b = page.find("</script>", a);
  if (a == std::string::npos || b == std::string::npos) throw std::runtime_error("no data in page");
  return json::parse(page.substr(a + open.size(), b - a - open.size()));
}

class TempDir {
 public:
  TempDir() : path_(fs::temp_directory_path() / ("nbv_report_" + std::to_string(::getpid()) + "_" +
                                                  std::to_string(counter_++))) {
    fs::remove_all(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

json nbv(int rank, double gain) {
  return {{"rank", rank}, {"gain", gain}, {"view", {{"position", {1.0, 2.0, 3.0}}, {"yaw", 0.5}}}};
}

TEST(ReportWriter, WritesOneWholePageAtomically) {
  TempDir dir;
  report::ReportData d;
  d.nbvs = json::array({nbv(1, 10.0)});
  const auto first = report::writeReport(dir.path() / "sub", d);  // creates the folder
  EXPECT_EQ(first, dir.path() / "sub" / "report.html");
  d.nbvs.push_back(nbv(2, 5.0));
  report::writeReport(dir.path() / "sub", d);  // replaces, no temporary left behind
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir.path() / "sub")) files.push_back(e.path());
  ASSERT_EQ(files.size(), 1U);
  const std::string page = readAll(first);
  EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0U);
  EXPECT_NE(page.find("</html>"), std::string::npos);
  EXPECT_EQ(embedded(page)["nbvs"].size(), 2U);
}

TEST(ReportWriter, PageIsSelfContained) {
  const std::string page = report::renderReport({});
  // three.js is inlined (its WebGL renderer is in the bundle), nothing is fetched.
  EXPECT_NE(page.find("WebGLRenderer"), std::string::npos);
  EXPECT_EQ(page.find("<script src"), std::string::npos);
  EXPECT_EQ(page.find("<link"), std::string::npos);
  EXPECT_EQ(page.find("https://"), std::string::npos) << "a URL in the page: a CDN or a link";
  EXPECT_NE(page.find("Content-Security-Policy"), std::string::npos);
  EXPECT_GT(page.size(), 300000U);
}

TEST(ReportWriter, EscapesTextThatWouldCloseTheScript) {
  report::ReportData d;
  d.title = "a</script><script>alert(1)</script> & <!-- b";
  d.run = {{"world", "</SCRIPT>"}, {"bad utf-8", std::string("\xff\xfe")}};
  const std::string page = report::renderReport(d);
  EXPECT_EQ(page.find("alert(1)</script>"), std::string::npos);
  EXPECT_EQ(page.find("<!-- b"), std::string::npos);
  const json back = embedded(page);
  EXPECT_EQ(back["title"], d.title);
  EXPECT_EQ(back["run"]["world"], "</SCRIPT>");
  EXPECT_TRUE(back["run"]["bad utf-8"].is_string());  // replaced, not thrown
}

TEST(ReportWriter, ThinsLargeCloudsEvenlyAndDropsNonFinitePoints) {
  report::ReportData d;
  for (int i = 0; i < 10000; ++i) d.cloud.emplace_back(static_cast<float>(i), 0.0F, 1.23456F);
  d.cloud[5] = Eigen::Vector3f(std::numeric_limits<float>::quiet_NaN(), 0.0F, 0.0F);
  report::ReportOptions o;
  o.maxCloudPoints = 100;
  const json p = report::reportPayload(d, o);
  const json& flat = p["cloud"];
  ASSERT_EQ(flat.size(), 300U);
  EXPECT_EQ(p["counts"]["cloud"], 10000);
  EXPECT_DOUBLE_EQ(flat[2].get<double>(), 1.235);  // millimetres
  // Evenly spread: x steps of ~100 from the start to the end of the cloud.
  EXPECT_LT(flat[0].get<double>(), 1.0);
  EXPECT_GT(flat[297].get<double>(), 9800.0);
  for (std::size_t i = 3; i < flat.size(); i += 3)
    EXPECT_NEAR(flat[i].get<double>() - flat[i - 3].get<double>(), 100.0, 1.5);
  // Below the limit nothing is dropped but the NaN.
  o.maxCloudPoints = 1000000;
  EXPECT_EQ(report::reportPayload(d, o)["cloud"].size(), 3U * 9999U);
}

TEST(ReportWriter, ThinnedTrajectoryEndsWhereTheFlightEnded) {
  report::ReportData d;
  for (int i = 0; i <= 999; ++i) d.trajectory.emplace_back(0.1F * i, i, 0.0F, 5.0F);
  report::ReportOptions o;
  o.maxTrajectoryStates = 10;
  const json t = report::reportPayload(d, o)["trajectory"];
  ASSERT_EQ(t.size(), 10U);
  EXPECT_EQ(t.front()[1], 0.0);
  EXPECT_EQ(t.back()[1], 999.0);
  o.maxTrajectoryStates = 0;
  EXPECT_TRUE(report::reportPayload(d, o)["trajectory"].empty());
}

TEST(ReportWriter, KeepsTheHighestGainCells) {
  report::ReportData d;
  for (int i = 0; i < 50; ++i) d.gain.push_back({Eigen::Vector3f(i, 0, 0), static_cast<float>(i % 10)});
  report::ReportOptions o;
  o.maxGainCells = 5;
  const json cells = report::reportPayload(d, o)["gain"]["cells"];
  ASSERT_EQ(cells.size(), 5U);
  for (const auto& c : cells) EXPECT_EQ(c[3], 9.0);
}

TEST(ReportWriter, FlattensBenchFilesAndKeepsTheirBackend) {
  report::ReportData d;
  d.bench = json::array({{{"backend", "cuda"}, {"runs", {{{"particles", 10}, {"ms_per_step", 1.0}}}}},
                         {{"backend", "cpu"}, {"particles", 10}, {"ms_per_step", 3.0}}});
  const json runs = report::reportPayload(d)["bench"];
  ASSERT_EQ(runs.size(), 2U);
  EXPECT_EQ(runs[0]["backend"], "cuda");
  EXPECT_EQ(runs[1]["backend"], "cpu");
}

TEST(ReportWriter, AcceptsTheWholeNbvsFile) {
  report::ReportData d;
  d.nbvs = {{"backend", "cpu"}, {"steps", 800}, {"nbvs", {nbv(1, 4.0), nbv(2, 3.0)}}};
  EXPECT_EQ(report::reportPayload(d)["nbvs"].size(), 2U);
}

TEST(ReportWriter, MalformedPartsNameTheField) {
  auto message = [](const report::ReportData& d) {
    try {
      report::reportPayload(d);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  report::ReportData d;
  d.nbvs = json::array({nbv(1, 1.0), {{"rank", 2}, {"gain", 1.0}, {"view", {{"yaw", 0}}}}});
  EXPECT_NE(message(d).find("nbvs[1].view.position"), std::string::npos) << message(d);
  d = {};
  d.route = {{"waypoints", {{{"position", {0, 0}}}}}};
  EXPECT_NE(message(d).find("route.waypoints[0].position"), std::string::npos) << message(d);
  d.route = {{"waypoints", json::array()},
             {"sorties", {{{"waypoints", {{{"position", {0, 0, 0}}}}}}, {{"waypoints", {{{"position", {0}}}}}}}}};
  EXPECT_NE(message(d).find("route.sorties[1].waypoints[0].position"), std::string::npos) << message(d);
  d = {};
  d.truthVertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  d.truthTriangles = {{0, 1, 3}};
  EXPECT_NE(message(d).find("truthTriangles[0] index 3"), std::string::npos) << message(d);
  d = {};
  d.coverage = "0.5";
  EXPECT_NE(message(d).find("coverage"), std::string::npos) << message(d);
}

TEST(ReportWriter, UnwritableFolderIsARuntimeErrorNamingIt) {
  TempDir dir;
  fs::create_directories(dir.path());
  std::ofstream(dir.path() / "file") << "x";
  try {
    report::writeReport(dir.path() / "file" / "out", {});
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find((dir.path() / "file").string()), std::string::npos) << e.what();
  }
}

TEST(ReportPng, ChromiumRendersTheKeyFigures) {
  ASSERT_TRUE(report::findChromium()) << "chromium is not installed: run scripts/install-deps.sh";
  TempDir dir;
  report::ReportData d;
  for (int i = 0; i < 1000; ++i) d.cloud.emplace_back(i % 40, i / 40, 0.0F);
  const auto html = report::writeReport(dir.path(), d);
  ASSERT_TRUE(report::writeReportPng(html, dir.path() / "report.png", 800, 500));
  const std::string png = readAll(dir.path() / "report.png");
  ASSERT_GT(png.size(), 1000U);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  // The IHDR chunk carries the size asked for.
  auto be32 = [&](std::size_t at) {
    return (static_cast<unsigned char>(png[at]) << 24) | (static_cast<unsigned char>(png[at + 1]) << 16) |
           (static_cast<unsigned char>(png[at + 2]) << 8) | static_cast<unsigned char>(png[at + 3]);
  };
  EXPECT_EQ(be32(16), 800U);
  EXPECT_EQ(be32(20), 500U);
  EXPECT_THROW(report::writeReportPng(dir.path() / "missing.html", dir.path() / "x.png"), std::runtime_error);
}

TEST(ReportPng, MissingChromiumIsReportedNotThrown) {
  ::setenv("NBV_CHROMIUM", "/nonexistent/chromium", 1);
  EXPECT_FALSE(report::findChromium());
  EXPECT_FALSE(report::writeReportPng("/nonexistent/report.html", "/nonexistent/report.png"));
  ::unsetenv("NBV_CHROMIUM");
}

TEST(LiveView, ServesThePageAndItsUpdatesOnLoopback) {
  report::LiveView view({/*port=*/0, {}});
  view.start();
  ASSERT_GT(view.port(), 0);
  EXPECT_EQ(view.url(), "http://127.0.0.1:" + std::to_string(view.port()) + "/");
  httplib::Client client("127.0.0.1", view.port());
  auto page = client.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_TRUE(embedded(page->body)["live"].get<bool>());

  auto before = client.Get("/data.json");
  ASSERT_TRUE(before);
  const auto v0 = json::parse(before->body)["version"].get<std::uint64_t>();
  report::ReportData d;
  d.nbvs = json::array({nbv(1, 7.0)});
  view.update(d);
  auto after = client.Get("/data.json");
  ASSERT_TRUE(after);
  const json a = json::parse(after->body);
  EXPECT_EQ(a["version"].get<std::uint64_t>(), v0 + 1);
  EXPECT_EQ(a["nbvs"].size(), 1U);
  EXPECT_EQ(client.Get("/elsewhere")->status, 404);

  view.stop();
  view.stop();
  EXPECT_FALSE(client.Get("/data.json"));
}

TEST(LiveView, BusyPortIsAClearError) {
  report::LiveView first({0, {}});
  first.start();
  report::LiveView second({first.port(), {}});
  try {
    second.start();
    FAIL() << "bound a busy port";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(first.port())), std::string::npos) << e.what();
  }
  EXPECT_THROW(report::LiveView({70000, {}}), std::invalid_argument);
}

TEST(ProgressBar, RendersFractionAmountsAndNote) {
  EXPECT_EQ(report::ProgressBar::render("explore", 75.0, 150.0, 10, "coverage 61%"),
            "explore [#####.....]  50% 75.0/150  coverage 61%");
  EXPECT_EQ(report::ProgressBar::render("load", 500.0, 0.0, 10, ""), "load 500");
  EXPECT_EQ(report::ProgressBar::render("x", 300.0, 150.0, 4, ""), "x [####] 100% 300/150");
}

TEST(ProgressBar, SilentWhenNotATerminal) {
  std::FILE* file = std::tmpfile();
  ASSERT_NE(file, nullptr);
  {
    report::ProgressBar bar("bench", 10.0, file);
    EXPECT_FALSE(bar.enabled());
    for (int i = 0; i <= 10; ++i) bar.update(i);
    bar.finish("done");
  }
  EXPECT_EQ(std::ftell(file), 0L);
  std::fclose(file);
}

TEST(ProgressBar, InALogWritesALineAsEachTenthIsPassed) {
  std::FILE* file = std::tmpfile();
  ASSERT_NE(file, nullptr);
  {
    report::ProgressBar bar("plan: particles", 64.0, file, report::ProgressBar::Mode::Log);
    EXPECT_TRUE(bar.enabled());
    for (int i = 1; i <= 60; ++i) bar.update(i, "tiles");
    bar.finish("tiles");  // 100 % not yet written: finish writes it
  }
  std::rewind(file);
  char buffer[4096] = {};
  const std::size_t n = std::fread(buffer, 1, sizeof buffer - 1, file);
  std::fclose(file);
  std::vector<std::string> lines;
  std::istringstream in(std::string(buffer, n));
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  // 1/64 is in the first tenth, then 7/64 (10.9 %) ... 58/64 (90.6 %), then the finish.
  ASSERT_EQ(lines.size(), 11u) << std::string(buffer, n);
  EXPECT_EQ(lines.front().rfind("plan: particles [", 0), 0u) << lines.front();
  EXPECT_NE(lines[1].find(" 11% 7.0/64.0  ETA "), std::string::npos) << lines[1];
  EXPECT_NE(lines[9].find(" 91% 58.0/64.0  ETA "), std::string::npos) << lines[9];
  EXPECT_NE(lines.back().find("100% 64.0/64.0  tiles"), std::string::npos) << lines.back();
  EXPECT_EQ(std::string(buffer, n).find('\r'), std::string::npos) << "a log line is never redrawn";
}

TEST(ProgressBar, DrawsAndEndsTheLineWhenEnabled) {
  std::FILE* file = std::tmpfile();
  ASSERT_NE(file, nullptr);
  {
    report::ProgressBar bar("bench", 10.0, file, true);
    bar.update(5.0, "half");
    bar.update(6.0);  // within 100 ms: not drawn
    bar.finish("done");
    bar.update(7.0);  // after finish: ignored
  }
  std::rewind(file);
  char buffer[512] = {};
  const std::size_t n = std::fread(buffer, 1, sizeof buffer - 1, file);
  std::fclose(file);
  const std::string out(buffer, n);
  // The time left follows the amounts (0 s here: the steps take no time).
  EXPECT_NE(out.find("\rbench [############............]  50% 5.0/10.0  ETA 0 s  half"), std::string::npos) << out;
  EXPECT_NE(out.find("60% 6.0/10.0  ETA 0 s  done\033[K\n"), std::string::npos) << out;
  EXPECT_EQ(out.find("70%"), std::string::npos);
}

}  // namespace
