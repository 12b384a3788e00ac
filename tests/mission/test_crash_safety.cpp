// Crash safety of `nbv explore`: kill -9 at any moment leaves every output file whole (from
// the last checkpoint) or absent, and `--resume DIR` goes on from the last checkpoint to the
// end. Runs the real program (NBV_EXECUTABLE) on the embedded default world with a light config.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../support/nbv_process.hpp"
#include "mapping/cloud_io.hpp"
#include "mapping/occupancy_map.hpp"

namespace {

namespace fs = std::filesystem;

const char* kQuickConfig = R"(mission:
  flight_time_budget_s: 240
  reserve_s: 20
loop:
  checkpoint_interval_s: 15
particle:
  backend: cpu
  simulation:
    particle_count: 2048
    max_steps: 600
sensors:
  hokuyo2d:
    beams: 271
    rate_hz: 20
coverage:
  samples_per_m2: 2
  voxel_size_m: 1
)";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

using nbv_test::startNbv;

int waitFor(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

/// Every output present is whole: JSON parses, the map and the cloud load, the CSV and the
/// page end where they should.
void expectWholeOutputs(const fs::path& out) {
  if (fs::exists(out / "summary.json")) {
    EXPECT_NO_THROW(nlohmann::json::parse(slurp(out / "summary.json")));
  }
  if (fs::exists(out / "map.bt")) {
    EXPECT_NO_THROW(mapping::OccupancyMap::load((out / "map.bt").string()));
  }
  if (fs::exists(out / "cloud.pcd")) {
    EXPECT_NO_THROW(mapping::loadCloud((out / "cloud.pcd").string()));
  }
  if (fs::exists(out / "trajectory.csv")) {
    EXPECT_EQ(slurp(out / "trajectory.csv").back(), '\n');
  }
  if (fs::exists(out / "report.html")) {
    const std::string page = slurp(out / "report.html");
    EXPECT_NE(page.rfind("</html>"), std::string::npos);
  }
}

TEST(CrashSafety, KilledRunsLeaveWholeFilesAndResumeToTheEnd) {
  const fs::path dir = fs::temp_directory_path() / ("nbv_crash_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "quick.yaml") << kQuickConfig;
  const fs::path out = dir / "out", log = dir / "log.txt";

  // First run: killed once its first checkpoint is down.
  pid_t pid = startNbv({"explore", "--config", (dir / "quick.yaml").string(), "--out", out.string()}, log);
  for (int i = 0; i < 3000 && !fs::exists(out / "checkpoint" / "latest"); ++i) {  // 300 s: sanitizer builds are slow
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(fs::exists(out / "checkpoint" / "latest")) << slurp(log);
  kill(pid, SIGKILL);
  EXPECT_TRUE(WIFSIGNALED(waitFor(pid)));
  expectWholeOutputs(out);
  const int first = std::stoi(slurp(out / "checkpoint" / "latest"));

  // Resumed runs killed at staggered moments (some inside a checkpoint's writes).
  for (int delay_ms : {700, 1500, 2600}) {
    pid = startNbv({"explore", "--resume", out.string()}, log);
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    kill(pid, SIGKILL);
    waitFor(pid);
    expectWholeOutputs(out);
    ASSERT_TRUE(fs::exists(out / "checkpoint" / "latest")) << slurp(log);
  }
  EXPECT_GE(std::stoi(slurp(out / "checkpoint" / "latest")), first);

  // And the last one goes to the end: landed, a final reason, no checkpoint left behind.
  pid = startNbv({"explore", "--resume", out.string()}, log);
  const int status = waitFor(pid);
  ASSERT_TRUE(WIFEXITED(status)) << slurp(log);
  EXPECT_EQ(WEXITSTATUS(status), 0) << slurp(log);
  expectWholeOutputs(out);
  const nlohmann::json summary = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(summary["termination"].get<std::string>().find("running"), std::string::npos) << summary["termination"];
  EXPECT_GT(summary["rounds"].get<int>(), first);
  EXPECT_EQ(summary["collisions"], 0);
  EXPECT_FALSE(fs::exists(out / "checkpoint"));
  for (const auto& entry : fs::directory_iterator(out)) {  // what killed writes left is gone
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
  }
  EXPECT_NE(slurp(log).find("resumed after round"), std::string::npos);
  fs::remove_all(dir);
}

TEST(CrashSafety, ResumeWithoutACheckpointIsAClearError) {
  const fs::path dir = fs::temp_directory_path() / ("nbv_nockpt_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const pid_t pid = startNbv({"explore", "--resume", dir.string()}, dir / "log.txt");
  const int status = waitFor(pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_NE(WEXITSTATUS(status), 0);
  EXPECT_NE(slurp(dir / "log.txt").find("no checkpoint here"), std::string::npos) << slurp(dir / "log.txt");
  fs::remove_all(dir);
}

}  // namespace
