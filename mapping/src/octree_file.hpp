#pragma once
// Internal: OctoMap .bt / .ot files, validated before OctoMap reads them (its readers
// recurse without bounds on corrupt bodies and read past the end of truncated ones).
#include <cstddef>
#include <string>

namespace octomap {
class OcTree;
}

namespace mapping::detail {

struct OcTreeFile {
  bool binary = true;         ///< .bt (max-likelihood) or .ot (full log-odds)
  double resolution = 0.0;    ///< m
  std::size_t nodes = 0;      ///< header's node count, checked against the body
  std::string body;           ///< the node data, exactly as long as the nodes need
};

/// Reads and checks a .bt/.ot file; std::runtime_error naming the file and the problem.
OcTreeFile readOcTreeFile(const std::string& path);

/// Writes a .bt or .ot (by extension) atomically.
void saveOcTree(const octomap::OcTree& tree, const std::string& path);

}  // namespace mapping::detail
