#pragma once
// Shared by the fuzz targets. The loaders under test take a path (the format comes from the
// extension), so each input is written to one temporary file per process, rewritten on
// every run.
#include <pcl/console/print.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>

namespace nbv_fuzz {

/// Writes `data` to "$TMPDIR/nbv-fuzz-<pid>-input<ext>" and returns that path.
inline std::string writeInput(const std::uint8_t* data, std::size_t size, const std::string& ext) {
  const char* dir = std::getenv("TMPDIR");
  const std::string path = std::string(dir && *dir ? dir : "/tmp") + "/nbv-fuzz-" + std::to_string(::getpid()) +
                           "-input" + ext;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) std::abort();  // the harness, not the loader, failed
  return path;
}

/// Logging and PCL's console chatter off: they would cost most of the time per input.
inline void quiet() {
  spdlog::set_level(spdlog::level::off);
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
}

/// Runs `load`. A std::runtime_error or std::invalid_argument is the loader refusing bad
/// input, which is what it should do. Anything else is a finding: a crash, a sanitizer
/// report, a hang, an allocation past -rss_limit_mb, or another exception (std::bad_alloc
/// from a size taken on trust, std::logic_error from a broken invariant, ...), which escapes
/// and aborts.
template <class Load>
int run(Load&& load) {
  try {
    load();
  } catch (const std::runtime_error&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}

}  // namespace nbv_fuzz
