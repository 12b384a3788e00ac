// The bad-input corpus: the real `nbv` program, run as a subprocess on bad files and bad
// values, must refuse each with a message that names the file, key or value, exit non-zero
// by itself (no signal: no crash, no sanitizer abort, no hang), and leave no half-written
// output. Clouds with some bad points among good ones are planned, with a warning that says
// how many points were dropped. Every bad file is generated here into a fresh folder.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "../support/las_file.hpp"
#include "../support/nbv_process.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace {

// ---- the cases ------------------------------------------------------------------------------

/// In args and expected fragments: {dir} is the case's folder, {data} the committed test data
/// (tests/mission/data), {out} the --out folder (inside {dir}).
struct Case {
  std::string name;
  std::vector<std::string> args;
  std::vector<std::string> expect;  ///< fragments the output must contain, in any order
  std::vector<std::pair<std::string, std::string>> files = {};  ///< written into {dir} first
  std::vector<std::string> folders = {};                        ///< created in {dir} first
  bool succeeds = false;  ///< bad points among good ones: exit 0 and a warning
  /// Bytes of memory the case is about; it is skipped on a host with that much available.
  double needs_more_memory_than = 0.0;
};

template <class T>
std::string bytesOf(const T& v) {
  return std::string(reinterpret_cast<const char*>(&v), sizeof v);
}

std::string floats(std::initializer_list<float> v) {
  std::string s;
  for (float f : v) s += bytesOf(f);
  return s;
}

std::string randomBytes(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::string s(n, '\0');
  for (char& c : s) c = static_cast<char>(rng() & 0xff);
  return s;
}

/// The committed test cloud (ground plane with one hole) as x, y, z triples.
std::vector<std::array<float, 3>> groundPoints() {
  std::ifstream in(std::string(NBV_TEST_PLAN_DATA) + "/ground_one_hole.xyz");
  std::vector<std::array<float, 3>> pts;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    std::array<float, 3> p{};
    if (s >> p[0] >> p[1] >> p[2]) pts.push_back(p);
  }
  return pts;
}

std::string pcdHeader(const std::string& points, const std::string& data, const std::string& fields = "x y z",
                      const std::string& size = "4 4 4", const std::string& type = "F F F",
                      const std::string& width = "") {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " + size +
         "\nTYPE " + type + "\nCOUNT 1 1 1\nWIDTH " + (width.empty() ? points : width) +
         "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + points + "\nDATA " + data + "\n";
}

std::string plyHeader(const std::string& format, const std::string& vertices, const std::string& more = "") {
  return "ply\nformat " + format + " 1.0\nelement vertex " + vertices +
         "\nproperty float x\nproperty float y\nproperty float z\n" + more + "end_header\n";
}

/// A LAS 1.2 point format 0 file of `count` points at (i, i, i) m; `edit` changes the header.
std::string lasFile(std::uint32_t header_count, std::uint32_t points,
                    const std::function<void(std::string&)>& edit = {}) {
  std::string h(227, '\0');
  std::memcpy(&h[0], "LASF", 4);
  h[24] = 1;
  h[25] = 2;
  const auto put = [&](std::size_t at, auto v) { std::memcpy(&h[at], &v, sizeof v); };
  put(94, std::uint16_t(227));
  put(96, std::uint32_t(227));
  put(104, std::uint8_t(0));
  put(105, std::uint16_t(20));
  put(107, header_count);
  for (int i = 0; i < 3; ++i) put(131 + 8 * i, 0.01);
  if (edit) edit(h);
  std::string body;
  for (std::uint32_t i = 0; i < points; ++i) {
    std::string r(20, '\0');
    const std::int32_t v = std::int32_t(100 * i);
    for (int a = 0; a < 3; ++a) std::memcpy(&r[4 * a], &v, 4);
    body += r;
  }
  return h + body;
}

/// The committed LAZ fixture tests/file_formats/laz/data/NAME (LASzip-written; format 1: 4
/// chunks of 400 points, 1300 in all), with `edit` applied.
std::string lazFixture(const std::string& name, const std::function<void(std::string&)>& edit = {}) {
  std::ifstream in(std::string(NBV_LAZ_DATA_DIR) + "/" + name, std::ios::binary);
  std::string b{std::istreambuf_iterator<char>(in), {}};
  if (edit) edit(b);
  return b;
}
template <class T>
void putAt(std::string& b, std::size_t at, T v) {
  std::memcpy(&b[at], &v, sizeof v);
}
/// Where the LAZ file `b` keeps its chunk table's offset (at the point data offset).
std::size_t chunkTableOffsetAt(const std::string& b) {
  std::uint32_t point_offset;
  std::memcpy(&point_offset, &b[96], 4);
  return point_offset;
}

/// A binary STL that claims `claimed` triangles and holds `held`.
std::string binaryStl(std::uint32_t claimed, std::uint32_t held) {
  std::string s(80, ' ');
  s += bytesOf(claimed);
  for (std::uint32_t t = 0; t < held; ++t) {
    s += floats({0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0});
    s += std::string(2, '\0');
  }
  return s;
}

/// An ASCII STL of the closed cube [0, 2]^3, z up.
std::string asciiStlCube() {
  const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  std::string s = "solid cube\n";
  for (const auto& f : faces) {
    s += "facet normal 0 0 0\nouter loop\n";
    for (int corner : f)
      s += "vertex " + std::to_string(2 * (corner & 1)) + " " + std::to_string((corner & 2)) + " " +
           std::to_string((corner & 4) / 2) + "\n";
    s += "endloop\nendfacet\n";
  }
  return s + "endsolid cube\n";
}

/// `nbv explore` on the cube with extra options and files; the message must hold `what`.
Case cubeWorld(const std::string& test, std::vector<std::string> extra, std::vector<std::string> what,
               std::vector<std::pair<std::string, std::string>> files = {}) {
  std::vector<std::string> args = {"explore", "--world", "{dir}/cube.stl", "--backend", "cpu", "--out", "{out}"};
  args.insert(args.end(), extra.begin(), extra.end());
  files.emplace_back("cube.stl", asciiStlCube());
  return {test, args, std::move(what), std::move(files)};
}

const std::string kPlan = "plan";
std::vector<std::string> planArgs(const std::string& cloud, const std::string& config = "{data}/plan_small.yaml") {
  return {kPlan, "--cloud", cloud, "--config", config, "--backend", "cpu", "--bbox", "0,0,0,6,6,6", "--start", "1,5,4",
          "--out", "{out}"};
}
std::vector<std::string> planWith(std::vector<std::string> extra) {
  std::vector<std::string> a = {kPlan, "--cloud", "{data}/ground_one_hole.xyz", "--config", "{data}/plan_small.yaml",
                                "--backend", "cpu", "--out", "{out}"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

/// `nbv plan` on a cloud file `name` holding `bytes`; the message must name the file.
Case cloud(const std::string& test, const std::string& name, const std::string& bytes, std::string what) {
  return {test, planArgs("{dir}/" + name), {"{dir}/" + name, std::move(what)}, {{name, bytes}}};
}

/// `nbv plan` with the mission YAML `yaml`; the message must name the file and `what`.
Case config(const std::string& test, const std::string& yaml, std::string what) {
  return {test, planArgs("{data}/ground_one_hole.xyz", "{dir}/mission.yaml"), {"{dir}/mission.yaml", std::move(what)},
          {{"mission.yaml", yaml}}};
}

/// `nbv explore` on a world file `name` holding `bytes`.
Case world(const std::string& test, const std::string& name, const std::string& bytes, std::string what) {
  return {test,
          {"explore", "--world", "{dir}/" + name, "--backend", "cpu", "--out", "{out}"},
          {"{dir}/" + name, std::move(what)},
          {{name, bytes}}};
}

/// The test ground as an AHN-like LAS 1.2 tile in RD New (corner 121 897, 487 397, NAP 10 m),
/// its CRS in GeoTIFF keys as `keys` say.
std::string rdTile(const std::vector<std::pair<std::uint16_t, std::uint16_t>>& keys) {
  std::vector<Eigen::Vector3d> pts;
  for (const auto& p : groundPoints()) pts.push_back(Eigen::Vector3d(121897.0 + p[0], 487397.0 + p[1], 10.0 + p[2]));
  nbv_test::LasLayout l;
  l.vlrs = {{"LASF_Projection", 34735, nbv_test::geoKeyDirectory(keys)}};
  return nbv_test::lasFile(l, pts);
}
const std::vector<std::pair<std::uint16_t, std::uint16_t>> kAhnKeys = {{1024, 1}, {3072, 28992}, {4096, 5709}};

/// `nbv plan` on an RD New tile file `{dir}/tile.las`, box and start in RD New.
std::vector<std::string> planTile(const std::string& config = "{data}/plan_small.yaml") {
  return {kPlan, "--cloud", "{dir}/tile.las", "--config", config, "--backend", "cpu", "--bbox",
          "121897,487397,10,121903,487403,16", "--start", "121898,487402,14", "--out", "{out}"};
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::vector<Case> cases() {
  const std::string pcd3 = pcdHeader("3", "binary") + floats({0, 0, 0, 1, 0, 0, 0, 1, 0});
  const auto ground = groundPoints();
  std::string ground_xyz, ground_pcd_body, ground_ply;
  for (const auto& p : ground) {
    ground_xyz += std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(p[2]) + "\n";
    ground_pcd_body += floats({p[0], p[1], p[2]});
    ground_ply += std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(p[2]) + "\n";
  }
  const float nan = std::nanf(""), inf = INFINITY;
  const std::string n = std::to_string(ground.size());

  std::vector<Case> c = {
      // --- a file that is not there, not a file, or empty ---------------------------------
      {"CloudMissing", planArgs("{dir}/nowhere.pcd"), {"{dir}/nowhere.pcd", "cannot open: No such file or directory"}},
      {"CloudIsAFolder", planArgs("{dir}/folder.ply"), {"{dir}/folder.ply", "not a regular file"}, {}, {"folder.ply"}},
      cloud("EmptyPcd", "empty.pcd", "", "empty cloud file (0 bytes)"),
      cloud("EmptyPly", "empty.ply", "", "empty cloud file (0 bytes)"),
      cloud("EmptyXyz", "empty.xyz", "", "empty cloud file (0 bytes)"),
      cloud("EmptyLas", "empty.las", "", "empty cloud file (0 bytes)"),
      cloud("CommentsOnlyXyz", "comments.xyz", "# x y z\n\n# nothing\n", "empty cloud (no points)"),
      // --- PCD: lying headers, truncated bodies, overflowing counts -------------------------
      cloud("PcdBinaryTruncated", "short.pcd", pcdHeader("100", "binary") + floats({0, 0, 0, 1, 1, 1}),
            "truncated: the binary body has 24 bytes, 100 points need 1200"),
      cloud("PcdWidthDiffersFromPoints", "width.pcd", pcdHeader("3", "binary", "x y z", "4 4 4", "F F F", "5") +
                                                          floats({0, 0, 0, 1, 0, 0, 0, 1, 0}),
            "WIDTH x HEIGHT (5) differs from POINTS (3)"),
      cloud("PcdPointsOverflowSize", "overflow.pcd",
            // 1537228672809129302 points x 12 bytes wraps a 64-bit size to 8.
            pcdHeader("1537228672809129302", "binary") + floats({0, 0, 0, 1, 1, 1}), "1537228672809129302 is out of range (at most 4294967295)"),
      cloud("PcdWidthTimesHeightOverflows", "wh.pcd",
            "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 4294967296\nHEIGHT 4294967296\n"
            "POINTS 0\nDATA ascii\n0 0 0\n",
            "WIDTH 4294967296 is out of range"),
      cloud("PcdNoXyzFields", "fields.pcd", pcdHeader("3", "binary", "a b c") + floats({0, 0, 0, 1, 0, 0, 0, 1, 0}),
            "no x/y/z fields"),
      cloud("PcdAsciiTruncated", "lines.pcd", pcdHeader("10", "ascii") + "0 0 0\n1 1 1\n2 2 2\n",
            "truncated: 3 data lines, POINTS says 10"),
      cloud("PcdAsciiNotANumber", "words.pcd", pcdHeader("3", "ascii") + "0 0 0\n1 one 1\n2 2 2\n",
            "'one' is not a number"),
      cloud("PcdCompressedSizesLie", "lzf.pcd",
            pcdHeader("3", "binary_compressed") + bytesOf(std::uint32_t(4)) + bytesOf(std::uint32_t(999)) + "abcd",
            "compressed body unpacks to 999 bytes, 3 points need 36"),
      cloud("PcdUnknownData", "zip.pcd", pcdHeader("3", "zip") + "xxxx", "unknown DATA 'zip'"),
      cloud("PcdOnlyNaN", "nan.pcd", pcdHeader("3", "binary") + floats({nan, 0, 0, inf, 1, 1, nan, nan, nan}),
            "no finite point (all 3 are NaN/Inf)"),
      cloud("PcdRandomBytes", "random.pcd", randomBytes(4096, 1), "not a PCD file"),
      cloud("PcdSizeListTooShort", "size.pcd", pcdHeader("3", "binary", "x y z", "4 4") + floats({0, 0, 0}),
            "SIZE lists 2 entries for 3 fields"),
      cloud("PcdBadType", "type.pcd", pcdHeader("3", "binary", "x y z", "4 4 4", "F F Q") + floats({0, 0, 0}),
            "field z has a bad SIZE/TYPE/COUNT"),
      cloud("TextAsPcd", "text.pcd", "hello, this is not a cloud\n", "unknown line 'hello,'"),
      // --- PLY --------------------------------------------------------------------------------
      cloud("PlyBinaryTruncated", "short.ply", plyHeader("binary_little_endian", "100") + floats({0, 0, 0, 1, 1, 1}),
            "truncated: the body ends inside element 'vertex' row 2"),
      cloud("PlyCountsWrapAround", "wrap.ply",
            // Element counts whose sum wraps a 64-bit count of rows to 0.
            plyHeader("ascii", "9223372036854775807",
                      "element face 9223372036854775807\nproperty list uchar int vertex_indices\n"
                      "element edge 2\nproperty int a\n") +
                "0 0 0\n",
            "element 'vertex' count 9223372036854775807 is out of range"),
      cloud("PlyHugeElementWithoutProperties", "rows.ply",
            plyHeader("binary_little_endian", "1", "element junk 4000000000\n") + floats({0, 0, 0}),
            "element 'junk' has 4000000000 rows but no properties"),
      cloud("PlyListCountPastTheEnd", "list.ply",
            plyHeader("binary_little_endian", "1", "element face 1\nproperty list uint int vertex_indices\n") +
                floats({0, 0, 0}) + bytesOf(std::uint32_t(0xffffffff)) + "abcd",
            "truncated: the body ends inside element 'face' row 0"),
      cloud("PlyNoEndHeader", "open.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n",
            "truncated: no end_header"),
      cloud("PlyUnknownFormat", "format.ply", plyHeader("binary_middle_endian", "1") + floats({0, 0, 0}),
            "unknown PLY format 'binary_middle_endian'"),
      cloud("PlyNoVertexElement", "faces.ply",
            "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n3 0 1 2\n",
            "no vertex element"),
      cloud("PlyAsciiTruncated", "lines.ply", plyHeader("ascii", "4") + "0 0 0\n1 1 1\n", "truncated: 2 data lines"),
      cloud("PlyAsciiNotANumber", "words.ply", plyHeader("ascii", "2") + "0 0 0\n1 x 1\n", "'x' is not a number"),
      cloud("PlyOnlyInfinite", "inf.ply", plyHeader("binary_little_endian", "2") + floats({inf, 0, 0, 0, -inf, 0}),
            "no finite point (all 2 are NaN/Inf)"),
      cloud("PlyBadPropertyType", "ptype.ply",
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty flt x\nend_header\n0\n",
            "unknown PLY property type 'flt'"),
      cloud("TextAsPly", "text.ply", "solid cube\nfacet normal 0 0 1\n", "not a PLY file (first line is not 'ply')"),
      // --- XYZ / CSV ----------------------------------------------------------------------------
      cloud("XyzNotANumber", "words.xyz", "1 2 3\n4 five 6\n", "line 2: 'five' is not a number"),
      cloud("XyzTooFewFields", "fields.xyz", "1 2 3\n1 2\n", "line 2: 2 fields, x/y/z need 3"),
      cloud("XyzOnlyNaN", "nan.xyz", "nan nan nan\ninf 1 2\n1 -inf 2\n", "no finite point (all 3 are NaN/Inf)"),
      cloud("XyzRandomBytes", "random.xyz", randomBytes(2048, 2) + std::string(1, '\0'), "binary data in a text cloud"),
      cloud("XyzNumberOutOfRange", "huge.xyz", "1e999 0 0\n", "line 1: '1e999' is out of range"),
      cloud("CsvHeaderWithoutXyz", "cols.csv", "a,b,c\n1,2,3\n", "the header names no x, y and z columns"),
      // --- LAS ------------------------------------------------------------------------------------
      cloud("LasTruncatedHeader", "short.las", lasFile(3, 3).substr(0, 100),
            "truncated: 100 bytes, a LAS header has at least 227"),
      cloud("LasNoSignature", "sig.las", std::string(300, 'x'), "not a LAS file (no 'LASF' signature)"),
      cloud("LasCountPastTheEnd", "count.las", lasFile(1000000, 4),
            "truncated: the header counts 1000000 points of 20 bytes, the file holds 4"),
      cloud("LasVersion2", "version.las", lasFile(3, 3, [](std::string& h) { h[24] = 2; }),
            "LAS version 2.2 is not supported"),
      cloud("LasZeroScale", "scale.las", lasFile(3, 3, [](std::string& h) { std::memset(&h[131], 0, 8); }),
            "bad scale or offset in the header (axis 0)"),
      cloud("LasPointsInsideHeader", "offset.las",
            lasFile(3, 3, [](std::string& h) { const std::uint32_t o = 100; std::memcpy(&h[96], &o, 4); }),
            "offset to point data 100 lies inside the header"),
      cloud("LazWithoutLaszipVlr", "novlr.laz", lasFile(3, 3, [](std::string& h) { h[104] = char(0x80); }),
            "compressed (LAZ) point data without a LASzip VLR"),
      cloud("LazFileCutShort", "cut.laz", lazFixture("f1.laz", [](std::string& b) { b.resize(b.size() * 2 / 3); }),
            "lies outside the point data"),
      cloud("LazChunkCutShort", "chunk.laz", lazFixture("f1.laz", [](std::string& b) {
              // chunk 3's second half is gone, the chunk table moved up behind it
              const std::size_t at = chunkTableOffsetAt(b);
              std::uint64_t table;
              std::memcpy(&table, &b[at], 8);
              const std::size_t cut = at + 8 + std::size_t(table - at - 8) * 5 / 8;
              b = b.substr(0, cut) + b.substr(std::size_t(table));
              putAt<std::uint64_t>(b, at, cut);
            }),
            "chunk 3 of 4: truncated (needs"),
      cloud("LazChunkTableOffsetWrong", "offset.laz",
            lazFixture("f1.laz", [](std::string& b) { putAt<std::uint64_t>(b, chunkTableOffsetAt(b), 1u << 30); }),
            "the chunk table's offset 1073741824 lies outside the point data"),
      cloud("LazUnknownCompressor", "compressor.laz",
            lazFixture("f1.laz", [](std::string& b) { putAt<std::uint16_t>(b, b.find("laszip encoded") + 52, 9); }),
            "unknown LASzip compressor 9"),
      cloud("LazUnknownItemVersion", "version.laz",
            lazFixture("f1.laz", [](std::string& b) { putAt<std::uint16_t>(b, b.find("laszip encoded") + 52 + 38, 7); }),
            "POINT10 version 7 is not supported"),
      cloud("LazPointCountLies", "count.laz",
            lazFixture("f1.laz", [](std::string& b) { putAt<std::uint32_t>(b, 107, 5000); }),
            "the header counts 5000 points, 4 chunks of 400 hold 1201 to 1600"),
      cloud("LazChunkCountLies", "chunks.laz", lazFixture("f1.laz", [](std::string& b) {
              std::uint64_t table;
              std::memcpy(&table, &b[chunkTableOffsetAt(b)], 8);
              putAt<std::uint32_t>(b, std::size_t(table) + 4, 2);
            }),
            "the header counts 1300 points, 2 chunks of 400 hold 401 to 800"),
      cloud("UnknownCloudExtension", "cloud.e57", "whatever", "unknown cloud format '.e57'"),
      // --- mission YAML -------------------------------------------------------------------------
      {"ConfigMissing", planArgs("{data}/ground_one_hole.xyz", "{dir}/none.yaml"),
       {"cannot read configuration file {dir}/none.yaml"}},
      {"ConfigIsAFolder", planArgs("{data}/ground_one_hole.xyz", "{dir}/conf.yaml"),
       {"{dir}/conf.yaml", "it is a folder"}, {}, {"conf.yaml"}},
      config("ConfigNotYaml", "mission: [1, 2\n", "not valid YAML"),
      config("ConfigRandomBytes", randomBytes(512, 3), "mission.yaml"),
      config("ConfigTopLevelList", "- mission\n- seed\n", "top level: expected a map of settings, got a list"),
      config("ConfigWrongType", "mission:\n  flight_time_budget_s: fast\n",
             "mission.yaml:2: mission.flight_time_budget_s: expected a number, got \"fast\""),
      config("ConfigUnknownKey", "mission:\n  seed: 3\n  bogus: 1\n", "mission.yaml:3: mission.bogus: unknown key"),
      config("ConfigUnknownSection", "missions:\n  seed: 1\n", "missions: unknown key"),
      config("ConfigKeyTwice", "mission:\n  seed: 1\n  seed: 2\n", "mission.seed: given twice"),
      config("ConfigSectionIsANumber", "planning: 5\n", "planning: expected a map of settings, got \"5\""),
      config("ConfigZeroParticles", "particle:\n  simulation:\n    particle_count: 0\n",
             "particle.simulation.particle_count"),
      config("ConfigNegativeRadius", "particle:\n  simulation:\n    particle_radius_m: -0.25\n",
             "particle.simulation.particle_radius"),
      config("ConfigParticleCountOverCap", "particle:\n  simulation:\n    particle_count: 100000000\n",
             "mission.yaml:3: particle.simulation.particle_count: must be in [1, 16777216], got 100000000"),
      config("ConfigVectorOfTwo", "vehicle:\n  size_m: [0.3, 0.3]\n",
             "vehicle.size_m: expected a list of 3 numbers [x, y, z], got a list"),
      config("ConfigUnknownChoice", "particle:\n  backend: gpu\n",
             "particle.backend: expected one of auto, cpu, cuda, got \"gpu\""),
      config("ConfigNegativeSeed", "mission:\n  seed: -1\n",
             "mission.seed: expected a non-negative integer, got \"-1\""),
      config("ConfigIntegerTooLarge", "mission:\n  max_rounds: 99999999999\n",
             "mission.max_rounds: value 99999999999 does not fit"),
      config("ConfigReserveOverBudget", "mission:\n  flight_time_budget_s: 300\n  reserve_s: 400\n",
             "reserve_s (400) must be less than flight_time_budget_s (300)"),
      config("ConfigNaN", "planning:\n  flight:\n    vmax_mps: .nan\n", "planning.flight.vmax_mps: expected a number"),
      config("ConfigFuelUnknownKey", "fuel:\n  refine: true\n", "mission.yaml:2: fuel.refine: unknown key"),
      config("ConfigFuelRingsInverted", "fuel:\n  candidate_rmin_m: 4\n  candidate_rmax_m: 2\n",
             "fuel: candidate_rmax_m (2) must be at least candidate_rmin_m (4)"),
      // --- command-line values ------------------------------------------------------------------
      {"BoxNotFinite", planWith({"--bbox", "0,0,0,6,6,nan"}), {"--bbox", "\"nan\" is not a finite number"}},
      {"BoxInfinite", planWith({"--bbox", "0,0,0,inf,6,6"}), {"--bbox", "\"inf\" is not a finite number"}},
      {"BoxFiveValues", planWith({"--bbox", "0,0,0,6,6"}), {"--bbox", "expected 6 comma-separated numbers, got 5"}},
      {"BoxInvertedOnOneAxis", planWith({"--bbox", "0,6,0,6,0,6"}), {"inverted or flat", "min (0, 6, 0)"}},
      {"StartBelowTheFloor", planWith({"--bbox", "0,0,0,6,6,6", "--start", "1,1,-2"}),
       {"(1, 1, -2) is outside the box"}},
      {"StartNotFinite", planWith({"--bbox", "0,0,0,6,6,6", "--start", "1,nan,2"}), {"--start", "\"nan\""}},
      {"MortonKeysOverflow",
       {kPlan, "--cloud", "{data}/ground_one_hole.xyz", "--config", "{dir}/morton.yaml", "--backend", "cpu",
        "--bbox", "0,0,0,513,513,2049", "--start", "1,5,4", "--out", "{out}"},
       {"hash_cell_size = 1", "cell_order morton", "2^30 spatial-hash keys"},
       {{"morton.yaml", "particle:\n  simulation:\n    particle_radius_m: 0.5\n    cell_order: morton\n"
                        "    gain_cell_horizontal_m: 4\n    gain_cell_vertical_m: 4\n"}}},
      {"TablesExceedHostMemory",
       {kPlan, "--cloud", "{data}/ground_one_hole.xyz", "--config", "{dir}/big.yaml", "--backend", "cpu", "--bbox",
        "0,0,0,512,512,512", "--start", "1,5,4", "--out", "{out}"},
       {"particle.simulation: the particle tables over the box need", "(particles 1792, spatial hash 16384, gain grid 16384)",
        "MiB available"},
       {{"big.yaml", "particle:\n  simulation:\n    particle_count: 16777216\n    gain_cell_vertical_m: 0.5\n"
                    "    tile_size_m: 0\n"}},  // one box: in tiles each table is a tile's
       {},
       false,
       34690.0 * 1048576.0},
      {"BenchZeroParticles", {"bench", "--backend", "cpu", "--particles", "0", "--steps", "1"},
       {"--particles: Value 0 not in range 1 to 16777216"}},
      {"BenchNegativeParticles", {"bench", "--backend", "cpu", "--particles", "100,-5", "--steps", "1"},
       {"--particles: Value -5 not in range 1 to 16777216"}},
      {"BenchZeroSteps", {"bench", "--backend", "cpu", "--particles", "100", "--steps", "0"},
       {"--steps: Value 0 not in range 1 to 2147483647"}},
      {"BenchNegativeColliders", {"bench", "--backend", "cpu", "--colliders", "-1", "--steps", "1"},
       {"--colliders: Value -1 not in range 0 to 2147483647"}},
      {"PlanWithoutCloud", {kPlan, "--backend", "cpu", "--out", "{out}"}, {"--cloud is required"}},
      {"ObservableUnknownWorld", {"worlds", "--observable", "--world", "atlantis"},
       {"--world 'atlantis' is neither an embedded world (urban", "nor a world file"}},
      {"ObservableWorldFileUnknownUpAxis", {"worlds", "--observable", "--world", "{dir}/cube.stl", "--up-axis", "q"},
       {"--up-axis:1: up_axis: expected one of"}, {{"cube.stl", asciiStlCube()}}},
      {"ObservableIndoorWorldWithTheOutdoorVehicle", {"worlds", "--observable", "--world", "office"},
       {"world 'office' with a vehicle of clearance ", "--config bench/explore_indoor.yaml"}},
      {"ObservableSeedWithoutFlag", {"worlds", "--seed", "2"}, {"--seed requires --observable"}},
      {"ObservableBadConfig", {"worlds", "--observable", "--world", "urban", "--config", "{dir}/mission.yaml"},
       {"{dir}/mission.yaml", "coverage.tau_m: must be > 0"}, {{"mission.yaml", "coverage: {tau_m: -1}\n"}}},
      // --- world files for `nbv explore` ----------------------------------------------------------
      {"WorldMissing", {"explore", "--world", "{dir}/nowhere.stl", "--backend", "cpu", "--out", "{out}"},
       {"{dir}/nowhere.stl", "does not exist"}},
      {"WorldUnknownName", {"explore", "--world", "atlantis", "--backend", "cpu", "--out", "{out}"},
       {"--world 'atlantis' is neither an embedded world (", "urban"}},
      {"WorldIsAFolder", {"explore", "--world", "{dir}/scene.obj", "--backend", "cpu", "--out", "{out}"},
       {"{dir}/scene.obj", "is a directory"}, {}, {"scene.obj"}},
      world("WorldEmptyStl", "empty.stl", "", "is empty"),
      world("WorldLazCutShort", "cut.laz", lazFixture("f7.laz", [](std::string& b) { b.resize(b.size() / 2); }),
            "lies outside the point data"),
      world("WorldStlRandomBytes", "random.stl", randomBytes(3000, 4), "could not be read"),
      world("WorldStlClaimsMoreTriangles", "short.stl", binaryStl(1000, 1), "could not be read"),
      world("WorldObjFaceIndexOutOfRange", "index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n", "index.obj"),
      world("WorldObjNaNVertex", "nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "not a finite number"),
      world("WorldPcdLyingHeader", "short.pcd", pcdHeader("1000", "binary") + floats({0, 0, 0}),
            "truncated: the binary body has 12 bytes, 1000 points need 12000"),
      world("WorldPlyCloudTruncated", "short.ply", plyHeader("binary_little_endian", "50") + floats({0, 0, 0}),
            "truncated: the body ends inside element 'vertex' row 1"),
      world("WorldPlyMeshFaceListPastTheEnd", "faces.ply",
            plyHeader("binary_little_endian", "3", "element face 1\nproperty list uchar int vertex_indices\n") +
                floats({0, 0, 0, 1, 0, 0, 0, 1, 0}) + std::string(1, char(200)) + bytesOf(std::int32_t(0)),
            "truncated: the body ends inside element 'face' row 0"),
      world("WorldPlyFaceOfTwoCorners", "line.ply",
            plyHeader("ascii", "3", "element face 2\nproperty list uchar int vertex_indices\n") +
                "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n2 0 1\n",
            "has a face of 2 corners (at least 3)"),
      cloud("PlyFaceRowShorterThanItsCount", "faces.ply",
            plyHeader("ascii", "3", "element face 1\nproperty list uchar int vertex_indices\n") +
                "0 0 0\n1 0 0\n0 1 0\n3 0 1\n",
            "line 13: 3 values, the header's fields need 4"),
      world("WorldVertexTooFarAway", "far.obj", "v 0 0 0\nv 1e30 0 0\nv 0 1 0\nf 1 2 3\n",
            "has a vertex farther than 1e6 m from the origin"),
      world("WorldUnsupportedExtension", "scene.fbx", "Kaydara FBX Binary", "unsupported extension '.fbx'"),
      // --- a world file's settings (world section, sidecar, options) and its start -----------------
      cubeWorld("WorldUnknownUpAxisOption", {"--up-axis", "w"},
                {"--up-axis:1: up_axis: expected one of +z, z, -z, +y, y, -y, +x, x, -x, got \"w\""}),
      cubeWorld("WorldUnknownUpAxisInYaml", {"--config", "{dir}/mission.yaml"},
                {"{dir}/mission.yaml:2: world.up_axis: expected one of", "got \"sideways\""},
                {{"mission.yaml", "world:\n  up_axis: sideways\n"}}),
      cubeWorld("WorldScaleZero", {"--scale", "0"}, {"--scale:1: scale: must be > 0, got 0"}),
      cubeWorld("WorldScaleNegativeInSidecar", {}, {"{dir}/cube.yaml:1: scale: must be > 0, got -2"},
                {{"cube.yaml", "scale: -2\n"}}),
      cubeWorld("WorldBoxNotContainingTheHome", {"--box", "0,0,0,4,4,3", "--home", "10,1,0"},
                {"home_m (10, 1, 0) lies outside the box box_min_m (0, 0, 0) - box_max_m (4, 4, 3)"}),
      cubeWorld("WorldBoxInYamlNotContainingTheHome", {"--config", "{dir}/mission.yaml"},
                {"{dir}/mission.yaml:2: world: home_m (1, 9, 0) lies outside the box"},
                {{"mission.yaml", "world:\n  box_min_m: [0, 0, 0]\n  box_max_m: [4, 4, 3]\n  home_m: [1, 9, 0]\n"}}),
      cubeWorld("WorldHomeOutsideTheDerivedBox", {"--home", "500,0,0"},
                {"{dir}/cube.stl': home_m (500, 0, 0) lies outside the box derived from it (-2, -2, 0) - (4, 4, 4)", "box_margin_m 2 m"}),
      cubeWorld("WorldHomeInsideASolidIsRefused", {"--home", "1,1,0", "--config", "{dir}/mission.yaml"},
                {"the home (1, 1, 0) does not fit the vehicle", "inside a solid",
                 "no free start within 0 m"},
                {{"mission.yaml", "world:\n  home_search_radius_m: 0\n"}}),
      {"WorldFileSettingWithAnEmbeddedWorld",
       {"explore", "--world", "urban", "--up-axis", "y", "--backend", "cpu", "--out", "{out}"},
       {"world.up_axis applies to world files; 'urban' is an embedded world"}},
      {"PlanStartInAnObstacleWithNoFreePositionNear",
       {kPlan, "--cloud", "{data}/ground_one_hole.xyz", "--config", "{dir}/mission.yaml", "--backend", "cpu",
        "--bbox", "0,0,0,6,6,6", "--start", "1,5,1", "--out", "{out}"},
       {"is in an obstacle", "no free position lies within world.home_search_radius_m 0 m"},
       {{"mission.yaml", "world:\n  home_search_radius_m: 0\n"}}},
      // --- georeferenced clouds: CRS records, --crs, --bbox-crs, vertical datums (issue 33) --------
      {"CrsUnknownToProj", planWith({"--crs", "EPSG:999999"}), {"EPSG:999999", "PROJ does not know it"}},
      {"CrsEmpty", planWith({"--crs", ""}), {"--crs: empty"}},
      {"CrsGeocentric", planWith({"--crs", "EPSG:4978"}), {"EPSG:4978", "not a projected or geographic 2-D CRS"}},
      {"BboxCrsUnknown", planWith({"--bbox-crs", "grid"}), {"--bbox-crs", "grid", "expected file or local"}},
      {"OriginBesideACrs", planWith({"--crs", "EPSG:28992", "--origin", "52,5,0"}),
       {"--origin", "georeferenced", "drop --origin"}},
      {"LasGeoKeyUserDefined", planTile(), {"{dir}/tile.las", "GeoKeyDirectory", "32767"},
       {{"tile.las", rdTile({{3072, 32767}})}}},
      {"LasGeoKeyUnknownEpsgCode", planTile(), {"EPSG:65000", "PROJ does not know it"},
       {{"tile.las", rdTile({{3072, 65000}})}}},
      {"LasGeoKeyDirectoryTruncated", planTile(), {"{dir}/tile.las", "NumberOfKeys 5 needs 48 bytes, the record has 32"},
       {{"tile.las", [] {
          std::string b = rdTile(kAhnKeys);  // 3 keys; the directory's header claims 5
          const std::uint16_t claimed = 5;
          std::memcpy(&b[227 + 54 + 6], &claimed, 2);
          return b;
        }()}}},
      {"LasVlrPastTheEnd", planTile(), {"{dir}/tile.las", "VLR 1 of 1", "runs past the end of the file"},
       {{"tile.las", [] {
          std::string b = rdTile(kAhnKeys);
          const std::uint16_t length = 65000;
          std::memcpy(&b[227 + 20], &length, 2);
          return b;
        }()}}},
      {"AbsoluteAltitudesFromNapWithoutItsGrid", planTile("{dir}/mission.yaml"), {"NAP height", "nlgeo2018"},
       {{"tile.las", rdTile(kAhnKeys)},
        {"mission.yaml", [] {
          std::string yaml = readFile(std::string(NBV_TEST_PLAN_DATA) + "/plan_small.yaml");
          return yaml.replace(yaml.find("export:\n"), 8, "export:\n  altitude_frame: absolute\n");
        }()}}},
      {"AhnTileInRdNewPlansWithoutOrigin", planTile(), {"RD New", "NBVs flown"}, {{"tile.las", rdTile(kAhnKeys)}}, {},
       true},

      // --- some bad points among good ones: planned, with a warning -----------------------------
      {"XyzSomeNaNPointsDropped", planArgs("{dir}/some_nan.xyz"), {"dropped 3 non-finite points", "NBVs flown"},
       {{"some_nan.xyz", ground_xyz + "nan 1 1\n1 inf 1\n1 1 -inf\n"}}, {}, true},
      {"PcdSomeNaNPointsDropped", planArgs("{dir}/some_nan.pcd"), {"dropped 2 non-finite points", "NBVs flown"},
       {{"some_nan.pcd", pcdHeader(std::to_string(ground.size() + 2), "binary") + ground_pcd_body +
                             floats({nan, 0, 0, 0, 0, nan})}},
       {}, true},
      {"PlySomeInfinitePointsDropped", planArgs("{dir}/some_inf.ply"), {"dropped 1 non-finite points", "NBVs flown"},
       {{"some_inf.ply", plyHeader("ascii", std::to_string(ground.size() + 1)) + "inf 0 0\n" + ground_ply}}, {}, true},
  };
  return c;
}

// ---- running nbv ------------------------------------------------------------------------------

std::string substitute(std::string s, const fs::path& dir, const fs::path& out) {
  const std::pair<std::string, std::string> vars[] = {
      {"{dir}", dir.string()}, {"{data}", NBV_TEST_PLAN_DATA}, {"{out}", out.string()}};
  for (const auto& [key, value] : vars) {
    for (std::size_t at; (at = s.find(key)) != std::string::npos;) s.replace(at, key.size(), value);
  }
  return s;
}

using nbv_test::NbvRun;
using nbv_test::runNbv;

/// Bytes the host can give now (MemAvailable), or 0 when unknown.
double availableMemory() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  double kib = 0;
  while (meminfo >> key >> kib) {
    if (key == "MemAvailable:") return kib * 1024.0;
    meminfo.ignore(1 << 20, '\n');
  }
  return 0.0;
}

/// The --out folder holds only whole files: no temporary left behind, every JSON parses.
void expectNoHalfWrittenOutput(const fs::path& out) {
  if (!fs::exists(out)) return;
  for (const auto& entry : fs::recursive_directory_iterator(out)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().filename().string();
    EXPECT_EQ(name.find(".tmp"), std::string::npos) << "temporary file left in --out: " << entry.path();
    if (entry.path().extension() == ".json") {
      std::ifstream in(entry.path());
      EXPECT_TRUE(nlohmann::json::accept(in)) << "half-written " << entry.path();
    }
  }
}

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class BadInput : public ::testing::TestWithParam<Case> {};

TEST_P(BadInput, RefusedClearlyWithoutCrash) {
  const Case& c = GetParam();
  if (c.needs_more_memory_than > 0.0 && availableMemory() >= c.needs_more_memory_than) {
    GTEST_SKIP() << "this host has more than " << c.needs_more_memory_than / 1048576.0 << " MiB available";
  }
  const fs::path dir = fs::path(::testing::TempDir()) / "nbv_bad_input" / c.name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path out = dir / "out";
  for (const auto& [name, bytes] : c.files) std::ofstream(dir / name, std::ios::binary) << bytes;
  for (const auto& name : c.folders) fs::create_directories(dir / name);
  std::vector<std::string> args;
  for (const std::string& a : c.args) args.push_back(substitute(a, dir, out));

  const NbvRun run = runNbv(args, dir / "output.txt", std::chrono::seconds(120));
  std::string command = "nbv";
  for (const std::string& a : args) command += " " + a;
  SCOPED_TRACE(command + "\n--- output ---\n" + run.output.substr(0, 4000));

  ASSERT_FALSE(run.timed_out) << "nbv hung (killed after 120 s)";
  ASSERT_TRUE(WIFEXITED(run.status)) << "nbv died of signal " << (WIFSIGNALED(run.status) ? WTERMSIG(run.status) : 0);
  for (const char* report : {"AddressSanitizer", "runtime error:", "LeakSanitizer", "terminate called"})
    EXPECT_EQ(run.output.find(report), std::string::npos) << "sanitizer or terminate report: " << report;
  if (c.succeeds) {
    EXPECT_EQ(WEXITSTATUS(run.status), 0);
  } else {
    EXPECT_NE(WEXITSTATUS(run.status), 0) << "nbv accepted the bad input";
  }
  for (const std::string& fragment : c.expect) {
    const std::string want = substitute(fragment, dir, out);
    EXPECT_NE(run.output.find(want), std::string::npos) << "the output lacks \"" << want << "\"";
  }
  expectNoHalfWrittenOutput(out);
}

INSTANTIATE_TEST_SUITE_P(bad_input, BadInput, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& info) { return info.param.name; });

TEST(bad_input_corpus, HasAtLeastFortyDistinctRefusals) {
  std::size_t refusals = 0;
  std::vector<std::string> names;
  for (const Case& c : cases()) {
    refusals += !c.succeeds;
    names.push_back(c.name);
  }
  std::sort(names.begin(), names.end());
  EXPECT_EQ(std::adjacent_find(names.begin(), names.end()), names.end()) << "two cases share a name";
  EXPECT_GE(refusals, 40u);
}

}  // namespace
