#include "octree_file.hpp"

#include <octomap/OcTree.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "file_formats/atomic_file.hpp"
#include "file_util.hpp"

namespace mapping::detail {

namespace {

constexpr unsigned kTreeDepth = 16;

/// Walks a node body without building it: counts nodes, bounds the depth, checks lengths.
class BodyChecker {
 public:
  BodyChecker(const std::string& path, const std::string& data, std::size_t begin, bool binary)
      : path_(path), data_(data), pos_(begin), binary_(binary) {}

  std::size_t run() {
    nodes_ = 1;  // the root
    binary_ ? binaryNode(0) : fullNode(0);
    return pos_;
  }
  std::size_t nodes() const { return nodes_; }

 private:
  unsigned char next() {
    if (pos_ >= data_.size()) throw std::runtime_error(path_ + ": truncated: the tree data ends early");
    return static_cast<unsigned char>(data_[pos_++]);
  }
  void tooDeep() const {
    throw std::runtime_error(path_ + ": corrupt tree data: nodes deeper than OctoMap's 16 levels");
  }
  // .bt: two bytes per inner node, two bits per child (01 occupied, 10 free leaf, 11 inner).
  void binaryNode(unsigned depth) {
    const unsigned bits = unsigned(next()) | (unsigned(next()) << 8);
    for (unsigned i = 0; i < 8; ++i) {
      const unsigned code = (bits >> (2 * i)) & 3u;
      if (code != 0) ++nodes_;
    }
    for (unsigned i = 0; i < 8; ++i) {
      if (((bits >> (2 * i)) & 3u) != 3u) continue;
      if (depth + 1 >= kTreeDepth) tooDeep();
      binaryNode(depth + 1);
    }
  }
  // .ot: a float log-odds value, then one byte of child-exists bits.
  void fullNode(unsigned depth) {
    for (int i = 0; i < 4; ++i) next();
    const unsigned children = next();
    for (unsigned i = 0; i < 8; ++i) {
      if (!(children & (1u << i))) continue;
      if (depth + 1 > kTreeDepth) tooDeep();
      ++nodes_;
      fullNode(depth + 1);
    }
  }

  const std::string& path_;
  const std::string& data_;
  std::size_t pos_;
  bool binary_;
  std::size_t nodes_ = 0;
};

std::string nextLine(const std::string& data, std::size_t& pos) {
  const std::size_t eol = data.find('\n', pos);
  const std::size_t end = eol == std::string::npos ? data.size() : eol;
  std::string line = data.substr(pos, end - pos);
  pos = eol == std::string::npos ? data.size() : eol + 1;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return line;
}

}  // namespace

OcTreeFile readOcTreeFile(const std::string& path) {
  const std::string ext = extensionOf(path);
  if (ext != ".bt" && ext != ".ot")
    throw std::runtime_error(path + ": not an OctoMap file (expected .bt or .ot)");
  const std::string data = readWholeFile(path);
  OcTreeFile f;
  f.binary = ext == ".bt";
  std::size_t pos = 0;
  const std::string first = nextLine(data, pos);
  const std::string expected = f.binary ? "# Octomap OcTree binary file" : "# Octomap OcTree file";
  if (first.rfind(expected, 0) != 0)
    throw std::runtime_error(path + ": not an OctoMap " + ext + " file (first line is not '" + expected + "')");
  std::string id;
  bool have_size = false, have_res = false, have_data = false;
  while (pos < data.size() && !have_data) {
    std::istringstream line(nextLine(data, pos));
    std::string token;
    line >> token;
    if (token.empty() || token[0] == '#') continue;
    if (token == "id") {
      line >> id;
    } else if (token == "size") {
      long long n = -1;
      have_size = bool(line >> n) && n >= 0;
      if (!have_size) throw std::runtime_error(path + ": bad 'size' in the header");
      f.nodes = std::size_t(n);
    } else if (token == "res") {
      have_res = bool(line >> f.resolution) && f.resolution > 0.0 && std::isfinite(f.resolution);
      if (!have_res) throw std::runtime_error(path + ": bad 'res' in the header");
    } else if (token == "data") {
      have_data = true;
    } else {
      throw std::runtime_error(path + ": unknown header field '" + token + "'");
    }
  }
  if (!have_data || !have_size || !have_res)
    throw std::runtime_error(path + ": header lacks " + std::string(!have_size ? "'size'" : !have_res ? "'res'" : "'data'"));
  if (!f.binary && id != "OcTree")
    throw std::runtime_error(path + ": holds a '" + id + "' tree, not an OcTree");
  if (f.nodes == 0) return f;
  BodyChecker checker(path, data, pos, f.binary);
  const std::size_t end = checker.run();
  if (checker.nodes() != f.nodes) {
    throw std::runtime_error(path + ": corrupt: the header says " + std::to_string(f.nodes) +
                             " nodes, the data holds " + std::to_string(checker.nodes()));
  }
  f.body = data.substr(pos, end - pos);
  return f;
}

void saveOcTree(const octomap::OcTree& tree, const std::string& path) {
  const std::string ext = extensionOf(path);
  if (ext != ".bt" && ext != ".ot")
    throw std::runtime_error(path + ": map files must end in .bt or .ot");
  file_formats::writeFileAtomically(path, [&](std::ostream& out) {
    if (!(ext == ".bt" ? tree.writeBinaryConst(out) : tree.write(out)))
      throw std::runtime_error(path + ": OctoMap failed to write the map");
  });
}

}  // namespace mapping::detail
