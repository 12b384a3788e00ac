#include "file_formats/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>

namespace file_formats {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const fs::path& path, const std::string& what) {
  throw std::runtime_error("cannot write " + path.string() + ": " + what);
}

/// Beside `path`, with the process id (two processes never share one) and the extension last.
fs::path temporaryBeside(const fs::path& path) {
  fs::path tmp = path;
  tmp.replace_filename(path.stem().string() + ".tmp" + std::to_string(static_cast<long>(::getpid())) +
                       path.extension().string());
  return tmp;
}

/// Flushes the temporary to disk and renames it over `path`; removes it on failure.
void commit(const fs::path& tmp, const fs::path& path) {
  const int fd = ::open(tmp.c_str(), O_RDONLY);
  const bool synced = fd >= 0 && ::fsync(fd) == 0;
  const int saved = errno;
  if (fd >= 0) ::close(fd);
  std::error_code ignored;
  if (!synced) {
    fs::remove(tmp, ignored);
    fail(path, std::string("flush: ") + std::strerror(saved));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    fs::remove(tmp, ignored);
    fail(path, "rename: " + why);
  }
}

}  // namespace

void writeFileAtomicallyByName(const fs::path& path, const std::function<void(const fs::path& tmp)>& write) {
  const fs::path tmp = temporaryBeside(path);
  try {
    write(tmp);
  } catch (...) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw;
  }
  commit(tmp, path);
}

void writeFileAtomically(const fs::path& path, const std::function<void(std::ostream&)>& write) {
  writeFileAtomicallyByName(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) fail(path, std::string("open: ") + std::strerror(errno));
    write(out);
    out.flush();
    if (!out) fail(path, "write failed");
  });
}

void writeFileAtomically(const fs::path& path, std::string_view contents) {
  writeFileAtomically(path, [&](std::ostream& out) { out.write(contents.data(), std::streamsize(contents.size())); });
}

}  // namespace file_formats
