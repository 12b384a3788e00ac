#pragma once
// Atomic file writes, the one way every module writes its outputs: into a temporary file
// beside the target (same folder, so the rename does not cross file systems), flushed to
// disk, then renamed over the target. A killed run leaves the old file, the whole new one,
// or none; never half a file.
#include <filesystem>
#include <functional>
#include <ostream>
#include <string_view>

namespace file_formats {

/// Writes `contents` to `path`. Throws std::runtime_error naming the path when it cannot be
/// written (missing folder, no permission, disk full).
void writeFileAtomically(const std::filesystem::path& path, std::string_view contents);

/// Writes what `write` puts into the stream. The same errors; an exception from `write`
/// leaves no temporary behind and reaches the caller unchanged.
void writeFileAtomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write);

/// For writers that insist on a file name (PCL, OctoMap, mesh writers): `write` writes the
/// temporary file it is given, whose name ends in `path`'s extension (writers pick the format
/// from it). The same errors.
void writeFileAtomicallyByName(const std::filesystem::path& path,
                               const std::function<void(const std::filesystem::path& tmp)>& write);

}  // namespace file_formats
