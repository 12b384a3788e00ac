#pragma once
// Internal: file names and whole-file reads for the mapping module's files (its writes go
// through file_formats/atomic_file.hpp).
#include <string>

namespace mapping::detail {

/// Lower-case extension with its dot (".pcd"), or "" when the name has none.
std::string extensionOf(const std::string& path);

/// The file's bytes; std::runtime_error naming it when it cannot be read.
std::string readWholeFile(const std::string& path);


}  // namespace mapping::detail
