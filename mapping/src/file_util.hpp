#pragma once
// Internal: whole-file reads and atomic writes for the mapping module's files.
#include <functional>
#include <ostream>
#include <string>

namespace mapping::detail {

/// Lower-case extension with its dot (".pcd"), or "" when the name has none.
std::string extensionOf(const std::string& path);

/// The file's bytes; std::runtime_error naming it when it cannot be read.
std::string readWholeFile(const std::string& path);

/// Writes through `write` into a temporary file beside `path`, then renames it over `path`,
/// so readers never see half a file. std::runtime_error naming the path on failure.
void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

/// Same, for writers that insist on a file name (PCL): `write` gets the temporary's name.
void writeFileAtomicallyByName(const std::string& path,
                               const std::function<void(const std::string& tmp)>& write);

}  // namespace mapping::detail
