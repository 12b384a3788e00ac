#pragma once
#include <filesystem>
#include <string_view>

namespace mission {

/// Writes `contents` to `path` through a temporary file in the same folder and a rename,
/// so a killed run leaves either the old file, the whole new one, or none.
/// Throws std::runtime_error naming the path when it cannot be written.
void writeFileAtomically(const std::filesystem::path& path, std::string_view contents);

}  // namespace mission
