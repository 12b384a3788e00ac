#pragma once
// Runs the real `nbv` program from a test: NBV_EXECUTABLE (its path) and
// NBV_LSAN_SUPPRESSIONS (fuzz/lsan.supp, so that third-party leaks do not fail a sanitizer
// build's exit status) come from tests/CMakeLists.txt.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace nbv_test {

/// Starts nbv with `args`, stdout and stderr appended to `log`; returns its pid (-1 when it
/// could not be started, with the reason in the log).
inline pid_t startNbv(const std::vector<std::string>& args, const std::filesystem::path& log) {
  std::vector<std::string> argv_s = {NBV_EXECUTABLE};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<std::string> env_s;
  std::string lsan = std::string("LSAN_OPTIONS=suppressions=") + NBV_LSAN_SUPPRESSIONS;
  for (char** e = environ; *e; ++e) {
    if (std::strncmp(*e, "LSAN_OPTIONS=", 13) == 0) lsan += std::string(":") + (*e + 13);
    else env_s.emplace_back(*e);
  }
  env_s.push_back(lsan);
  std::vector<char*> env;
  for (std::string& e : env_s) env.push_back(e.data());
  env.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), env.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    std::ofstream(log, std::ios::app) << "posix_spawn failed: " << std::strerror(rc) << "\n";
    return -1;
  }
  return pid;
}

struct NbvRun {
  int status = 0;          ///< waitpid's status; -1 when nbv could not be started
  bool timed_out = false;  ///< killed after the limit
  std::string output;      ///< the log: stdout and stderr together
};

/// Waits for `pid`, killing it after `limit`.
inline NbvRun waitForNbv(pid_t pid, const std::filesystem::path& log, std::chrono::seconds limit) {
  NbvRun run;
  if (pid < 0) {
    run.status = -1;
  } else {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (waitpid(pid, &run.status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() > deadline) {
        kill(pid, SIGKILL);
        waitpid(pid, &run.status, 0);
        run.timed_out = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  std::ifstream in(log, std::ios::binary);
  run.output.assign(std::istreambuf_iterator<char>(in), {});
  return run;
}

/// Runs nbv with `args` to its end (or `limit`), its output into a fresh `log`.
inline NbvRun runNbv(const std::vector<std::string>& args, const std::filesystem::path& log,
                     std::chrono::seconds limit) {
  std::filesystem::remove(log);
  return waitForNbv(startNbv(args, log), log, limit);
}

}  // namespace nbv_test
