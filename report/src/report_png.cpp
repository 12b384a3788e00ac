// report.png: the page's key figures rendered by headless Chromium (Debian's chromium).
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

#include <cctype>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "report/report.hpp"

#include "file_formats/atomic_file.hpp"

extern char** environ;

namespace report {
namespace {

namespace fs = std::filesystem;

bool executable(const fs::path& p) { return ::access(p.c_str(), X_OK) == 0 && fs::is_regular_file(p); }

/// Runs `args` with output discarded; kills it after `limit`. Returns the exit status.
int runQuietly(const std::vector<std::string>& args, std::chrono::seconds limit) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  // Its own process group, so a timeout ends Chromium's helper processes too.
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  pid_t pid = 0;
  const int err = posix_spawn(&pid, argv[0], &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  if (err != 0) throw std::runtime_error("report: cannot start " + args[0] + ": " + std::strerror(err));
  const auto deadline = std::chrono::steady_clock::now() + limit;
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      throw std::runtime_error("report: " + args[0] + " did not finish within " +
                               std::to_string(limit.count()) + " s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

/// file:// URL of an absolute path, percent-encoding all but unreserved characters and '/'.
std::string fileUrl(const fs::path& path) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string url = "file://";
  for (unsigned char c : fs::absolute(path).lexically_normal().string()) {
    if (std::isalnum(c) != 0 || c == '/' || c == '-' || c == '_' || c == '.' || c == '~') {
      url += static_cast<char>(c);
    } else {
      url += '%';
      url += kHex[c >> 4];
      url += kHex[c & 15];
    }
  }
  return url;
}

}  // namespace

std::optional<fs::path> findChromium() {
  if (const char* env = std::getenv("NBV_CHROMIUM"); env != nullptr && *env != '\0')
    return executable(env) ? std::optional<fs::path>(env) : std::nullopt;
  const char* path = std::getenv("PATH");
  std::string dirs = path != nullptr ? path : "/usr/bin:/bin";
  for (std::size_t start = 0; start <= dirs.size();) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const fs::path dir = dirs.substr(start, end - start);
    for (const char* name : {"chromium", "chromium-browser"})
      if (!dir.empty() && executable(dir / name)) return dir / name;
    start = end + 1;
  }
  return std::nullopt;
}

bool writeReportPng(const fs::path& html, const fs::path& png, int width, int height) {
  const auto chromium = findChromium();
  if (!chromium) {
    spdlog::warn("report: chromium is not installed (scripts/install-deps.sh installs it); "
                 "no {} written", png.string());
    return false;
  }
  if (width <= 0 || height <= 0)
    throw std::invalid_argument("report: PNG size " + std::to_string(width) + "x" +
                                std::to_string(height) + " must be positive");
  if (!fs::is_regular_file(html)) throw std::runtime_error("report: no page at " + html.string());
  // A throwaway profile, and nothing that would reach the network.
  const fs::path profile = fs::temp_directory_path() /
                           ("nbv-chromium-" + std::to_string(::getpid()) + "-" +
                            std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
  file_formats::writeFileAtomicallyByName(png, [&](const fs::path& tmp) {
    const std::vector<std::string> args = {
        chromium->string(), "--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
        "--disable-quic", "--no-first-run", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--hide-scrollbars",
        "--user-data-dir=" + profile.string(),
        "--window-size=" + std::to_string(width) + "," + std::to_string(height),
        "--screenshot=" + tmp.string(), fileUrl(html) + "#figure"};
    int status = 0;
    try {
      status = runQuietly(args, std::chrono::seconds(120));
    } catch (...) {
      fs::remove_all(profile);
      throw;
    }
    std::error_code ec;
    fs::remove_all(profile, ec);
    if (status != 0 || !fs::is_regular_file(tmp) || fs::file_size(tmp) == 0) {
      throw std::runtime_error("report: chromium failed (status " + std::to_string(status) +
                               ") to render " + png.string());
    }
  });
  return true;
}

}  // namespace report
