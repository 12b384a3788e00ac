// .pcd and .ply through PCL. PCL's readers trust their headers (and have crashed on files
// that lie), so each file's layout is checked first (file_formats); PCL only ever sees a
// file whose layout adds up, and whatever it throws is caught.
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <charconv>
#include <cstring>
#include <functional>
#include <iterator>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cloud_readers.hpp"
#include "file_formats/layout_check.hpp"
#include "file_formats/atomic_file.hpp"
#include "file_util.hpp"
#include "mapped_file.hpp"
#include "parallel/parallel_for.hpp"

namespace mapping::detail {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error(path + ": " + what);
}

/// x, y, z of every point of a PCLPointCloud2, whatever their numeric type, left in PCL's
/// buffer (see PackedXyz).
RawCloud extractXyz(const std::string& path, pcl::PCLPointCloud2& c, const char* format) {
  const pcl::PCLPointField* f[3] = {nullptr, nullptr, nullptr};
  for (const pcl::PCLPointField& field : c.fields)
    for (int a = 0; a < 3; ++a)
      if (field.name == std::string(1, char('x' + a))) f[a] = &field;
  if (!f[0] || !f[1] || !f[2]) fail(path, "no x/y/z fields");
  const std::size_t n = std::size_t(c.width) * c.height;
  if (c.data.size() < n * c.point_step) fail(path, "PCL read fewer bytes than the points need");
  PackedXyz packed;
  for (int a = 0; a < 3; ++a) {
    static const std::size_t width[] = {0, 1, 1, 2, 2, 4, 4, 4, 8};
    if (f[a]->datatype < 1 || f[a]->datatype > 8 || f[a]->offset + width[f[a]->datatype] > c.point_step)
      fail(path, "field " + f[a]->name + " has a bad type or offset");
    packed.offset[a] = f[a]->offset;
    packed.type[a] = f[a]->datatype;
  }
  packed.count = n;
  packed.step = c.point_step;
  packed.data = std::make_shared<const std::vector<std::uint8_t>>(std::move(c.data));
  packed.scan();
  RawCloud cloud;
  cloud.format = format;
  cloud.dropped_non_finite = n - packed.finiteCount();
  cloud.packed = std::move(packed);
  return cloud;
}

}  // namespace

Eigen::Vector3d PackedXyz::point(std::size_t i) const {
  double v[3] = {0.0, 0.0, 0.0};  // every datatype is handled: checked by extractXyz
  for (int a = 0; a < 3; ++a) {
    const std::uint8_t* p = data->data() + i * step + offset[a];
    switch (type[a]) {
#define NBV_FIELD(CODE, T)        \
  case CODE: {                    \
    T t;                          \
    std::memcpy(&t, p, sizeof t); \
    v[a] = double(t);             \
    break;                        \
  }
      NBV_FIELD(pcl::PCLPointField::INT8, std::int8_t)
      NBV_FIELD(pcl::PCLPointField::UINT8, std::uint8_t)
      NBV_FIELD(pcl::PCLPointField::INT16, std::int16_t)
      NBV_FIELD(pcl::PCLPointField::UINT16, std::uint16_t)
      NBV_FIELD(pcl::PCLPointField::INT32, std::int32_t)
      NBV_FIELD(pcl::PCLPointField::UINT32, std::uint32_t)
      NBV_FIELD(pcl::PCLPointField::FLOAT32, float)
      NBV_FIELD(pcl::PCLPointField::FLOAT64, double)
#undef NBV_FIELD
    }
  }
  return {v[0], v[1], v[2]};
}

void PackedXyz::scan() {
  finite.assign(chunks(), 0);
  std::vector<Eigen::AlignedBox3d> boxes(chunks());
  parallel::parallelFor(chunks(), 0, [&](std::size_t k) {
    for (std::size_t i = k * kChunk, end = std::min(count, i + kChunk); i < end; ++i) {
      const Eigen::Vector3d p = point(i);
      if (!p.allFinite()) continue;
      ++finite[k];
      boxes[k].extend(p);
    }
  });
  box.setEmpty();
  for (const Eigen::AlignedBox3d& b : boxes)
    if (!b.isEmpty()) box.extend(b);
}

std::size_t PackedXyz::finiteCount() const {
  std::size_t n = 0;
  for (std::size_t f : finite) n += f;
  return n;
}

void RawCloud::unpack() {
  if (!packed) return;
  points.reserve(packed->finiteCount());
  for (std::size_t i = 0; i < packed->count; ++i) {
    const Eigen::Vector3d p = packed->point(i);
    if (p.allFinite()) points.push_back(p);
  }
  packed.reset();
}

namespace {

/// Runs a PCL reader, turning its error codes and exceptions into our error.
template <class Read>
void runPcl(const std::string& path, Read&& read) {
  int rc = -1;
  try {
    rc = read();
  } catch (const std::exception& e) {
    fail(path, std::string("PCL could not read it: ") + e.what());
  }
  if (rc < 0) fail(path, "PCL could not read it (corrupt body)");
}

pcl::PointCloud<pcl::PointXYZ> toPcl(const std::vector<Eigen::Vector3f>& points) {
  pcl::PointCloud<pcl::PointXYZ> c;
  c.reserve(points.size());
  for (const Eigen::Vector3f& p : points) c.push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  return c;
}

}  // namespace

RawCloud readPcd(const std::string& path) {
  {
    const MappedFile file(path);
    file_formats::checkPcdLayout(path, file.bytes());
  }
  pcl::PCLPointCloud2 c;
  runPcl(path, [&] { return pcl::PCDReader().read(path, c); });
  return extractXyz(path, c, "pcd");
}

RawCloud readPly(const std::string& path) {
  {
    const MappedFile file(path);
    file_formats::checkPlyLayout(path, file.bytes());
  }
  pcl::PCLPointCloud2 c;
  runPcl(path, [&] { return pcl::PLYReader().read(path, c); });
  return extractXyz(path, c, "ply");
}

void writePcd(const std::string& path, const std::vector<Eigen::Vector3f>& points) {
  const auto c = toPcl(points);
  file_formats::writeFileAtomicallyByName(path, [&](const std::filesystem::path& tmp) {
    if (pcl::io::savePCDFileBinary(tmp.string(), c) < 0) fail(path, "PCL could not write it");
  });
}

void writePly(const std::string& path, const std::vector<Eigen::Vector3f>& points) {
  const auto c = toPcl(points);
  file_formats::writeFileAtomicallyByName(path, [&](const std::filesystem::path& tmp) {
    if (pcl::io::savePLYFileBinary(tmp.string(), c) < 0) fail(path, "PCL could not write it");
  });
}

}  // namespace mapping::detail
