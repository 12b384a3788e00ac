// Worlds from files (Assimp for meshes, PCL for point clouds) and exports.
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <unordered_set>

#include "file_formats/atomic_file.hpp"
#include "file_formats/layout_check.hpp"
#include "file_formats/number_text.hpp"
#include "describe.hpp"
#include "world_impl.hpp"

namespace fs = std::filesystem;

namespace sim_world {

namespace {

std::runtime_error fileError(const fs::path& file, const std::string& what) {
  return std::runtime_error("sim_world: world file '" + file.string() + "' " + what);
}

std::string lowerExtension(const fs::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

/// Largest |coordinate| of a world file's vertex, m.
constexpr double kMaxCoordinate = 1e6;

/// A finite vertex or point within kMaxCoordinate: beyond, float ray tracing (Embree) loses
/// the centimetres a world is made of, and voxel indices overflow.
void requireWithinReach(const fs::path& file, const Eigen::Vector3d& v) {
  if (!v.allFinite()) throw fileError(file, "has a vertex that is not a finite number");
  if (v.cwiseAbs().maxCoeff() > kMaxCoordinate)
    throw fileError(file, "has a vertex farther than 1e6 m from the origin (" + std::to_string(v.x()) + ", " +
                              std::to_string(v.y()) + ", " + std::to_string(v.z()) + ")");
}

std::string readBytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (!in) throw fileError(file, "could not be read");
  return bytes.str();
}

/// A mesh file's triangles (and, for a .ply without faces, its points).
struct Loaded {
  TriangleMesh mesh;
  std::vector<Eigen::Vector3d> points;
};

Loaded loadWithAssimp(const fs::path& file) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      file.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType |
                         aiProcess_PreTransformVertices | aiProcess_ValidateDataStructure);
  if (!scene) throw fileError(file, std::string("could not be read: ") + importer.GetErrorString());
  Loaded out;
  // Vertices at the same position become one (Assimp keeps them apart where their normals
  // differ, as in STL), so that the mesh's edges show whether it is closed.
  std::map<std::array<float, 3>, int> weld;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    if (mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) {
      std::vector<int> index(mesh->mNumVertices);
      for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
        const aiVector3D& p = mesh->mVertices[v];
        const auto [it, fresh] = weld.try_emplace({p.x, p.y, p.z}, static_cast<int>(out.mesh.vertices.size()));
        if (fresh) out.mesh.vertices.emplace_back(p.x, p.y, p.z);
        index[v] = it->second;
      }
      for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
        const aiFace& face = mesh->mFaces[f];
        if (face.mNumIndices != 3) continue;
        out.mesh.triangles.emplace_back(index[face.mIndices[0]], index[face.mIndices[1]], index[face.mIndices[2]]);
      }
    } else if (mesh->mPrimitiveTypes & aiPrimitiveType_POINT) {
      for (unsigned v = 0; v < mesh->mNumVertices; ++v)
        out.points.emplace_back(mesh->mVertices[v].x, mesh->mVertices[v].y, mesh->mVertices[v].z);
    }
  }
  return out;
}

std::vector<Eigen::Vector3d> loadPcd(const fs::path& file) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  pcl::PCDReader reader;
  if (reader.read(file.string(), cloud) < 0) throw fileError(file, "is not a readable .pcd point cloud");
  std::vector<Eigen::Vector3d> out;
  out.reserve(cloud.size());
  for (const auto& p : cloud)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) out.emplace_back(p.x, p.y, p.z);
  return out;
}

std::vector<Eigen::Vector3d> loadPlyPoints(const fs::path& file) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  pcl::PLYReader reader;
  if (reader.read(file.string(), cloud) < 0) throw fileError(file, "is not a readable .ply point cloud");
  std::vector<Eigen::Vector3d> out;
  out.reserve(cloud.size());
  for (const auto& p : cloud)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) out.emplace_back(p.x, p.y, p.z);
  return out;
}

/// Whether a .ply header declares faces (a mesh) rather than only vertices (a point cloud).
bool plyHasFaces(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::string line;
  while (std::getline(in, line) && line.rfind("end_header", 0) != 0) {
    std::istringstream words(line);
    std::string element, name;
    long count = 0;
    if (words >> element >> name >> count && element == "element" && name == "face") return count > 0;
  }
  return false;
}

/// Every occupied voxel becomes a solid cube; only faces between occupied and free voxels are
/// kept, so the result is the closed outer surface of the voxel set.
TriangleMesh voxelSurface(const std::vector<Eigen::Vector3d>& points, double size) {
  struct Hash {
    std::size_t operator()(const Eigen::Vector3i& v) const {
      return (static_cast<std::size_t>(v.x()) * 73856093u) ^ (static_cast<std::size_t>(v.y()) * 19349663u) ^
             (static_cast<std::size_t>(v.z()) * 83492791u);
    }
  };
  std::unordered_set<Eigen::Vector3i, Hash> occupied;
  for (const auto& p : points) occupied.insert((p / size).array().floor().cast<int>());
  // Sorted, so the mesh does not depend on the hash table's order.
  const std::set<std::array<int, 3>> cells = [&] {
    std::set<std::array<int, 3>> s;
    for (const auto& c : occupied) s.insert({c.x(), c.y(), c.z()});
    return s;
  }();
  TriangleMesh m;
  for (const auto& a : cells) {
    const Eigen::Vector3i c(a[0], a[1], a[2]);
    for (int axis = 0; axis < 3; ++axis) {
      for (int side : {-1, 1}) {
        Eigen::Vector3i nb = c;
        nb[axis] += side;
        if (occupied.count(nb)) continue;
        // The face's four corners, ordered counter-clockwise seen from outside.
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        Eigen::Vector3d base = c.cast<double>() * size;
        if (side > 0) base[axis] += size;
        Eigen::Vector3d du = Eigen::Vector3d::Zero(), dv = Eigen::Vector3d::Zero();
        du[u] = size;
        dv[v] = size;
        if (side < 0) std::swap(du, dv);
        const int o = static_cast<int>(m.vertices.size());
        m.vertices.insert(m.vertices.end(), {base, base + du, base + du + dv, base + dv});
        m.triangles.emplace_back(o, o + 1, o + 2);
        m.triangles.emplace_back(o, o + 2, o + 3);
      }
    }
  }
  return m;
}

void writeMeshPly(const TriangleMesh& m, const fs::path& file) {
  std::ofstream out(file, std::ios::binary);
  out << "ply\nformat binary_little_endian 1.0\ncomment nbv sim_world\nelement vertex " << m.vertices.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << m.triangles.size()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& v : m.vertices) {
    const float xyz[3] = {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
    out.write(reinterpret_cast<const char*>(xyz), sizeof xyz);
  }
  for (const auto& t : m.triangles) {
    const unsigned char three = 3;
    const std::int32_t idx[3] = {t[0], t[1], t[2]};
    out.write(reinterpret_cast<const char*>(&three), 1);
    out.write(reinterpret_cast<const char*>(idx), sizeof idx);
  }
  if (!out) throw std::runtime_error("sim_world: could not write '" + file.string() + "'");
}

void writeMeshObj(const TriangleMesh& m, const fs::path& file) {
  std::ofstream out(file);
  out << "# nbv sim_world mesh, metres, z up\n";
  out.precision(9);
  for (const auto& v : m.vertices) out << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  for (const auto& t : m.triangles) out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  if (!out) throw std::runtime_error("sim_world: could not write '" + file.string() + "'");
}

/// Loaded triangles or points in the world's frame (z up, metres: `settings`' up axis, units
/// and scale), in the settings' box or the derived one, with their ground slab and home.
World placedWorld(const fs::path& source, Loaded loaded, const WorldSettings& settings) {
  // A proper rotation: outward faces stay outward.
  const Eigen::Matrix3d to_world = metresPer(settings.units) * settings.scale * upAxisRotation(settings.up_axis);
  for (auto& p : loaded.points) requireWithinReach(source, p = to_world * p);
  bool solid = true;  // voxel surfaces are closed by construction
  if (loaded.mesh.triangles.empty()) {
    if (loaded.points.empty()) throw fileError(source, "holds no triangles and no points");
    loaded.mesh = voxelSurface(loaded.points, settings.cloud_voxel_m);
  } else {
    for (auto& v : loaded.mesh.vertices) v = to_world * v;
    solid = isWatertight(loaded.mesh);
  }
  for (const auto& v : loaded.mesh.vertices) requireWithinReach(source, v);
  Eigen::AlignedBox3d box;
  if (const auto given = settings.box()) {
    box = *given;
  } else {
    // The file's bounds with a margin to fly in, the floor on the lowest point.
    const Eigen::AlignedBox3d b = loaded.mesh.bounds();
    const double m = settings.box_margin_m;
    box = Eigen::AlignedBox3d(b.min() - Eigen::Vector3d(m, m, 0), b.max() + Eigen::Vector3d(m, m, m));
  }
  if (settings.home && !box.contains(*settings.home))
    throw std::invalid_argument("sim_world: world file '" + source.string() + "': home_m " + describe(*settings.home) +
                                " lies outside the box derived from it " + describe(box.min()) + " - " +
                                describe(box.max()) + " (its bounds, box_margin_m " +
                                file_formats::formatNumber(settings.box_margin_m) +
                                " m wider and above): give a home within it, or box_min_m and box_max_m");
  if (settings.floor) {
    // A closed slab, so that a closed mesh keeps its solid interiors; its sides lie past the box.
    const Eigen::Vector3d past(1, 1, 0);
    loaded.mesh.append(makeBox(Eigen::AlignedBox3d(box.min() - past - Eigen::Vector3d(0, 0, 0.5),
                                                   Eigen::Vector3d(box.max().x(), box.max().y(), box.min().z()) + past)));
  }
  return World::fromMesh(source.stem().string(), std::move(loaded.mesh), box, settings.home, solid);
}

}  // namespace

World World::fromFile(const fs::path& file, const WorldSettings& settings) {
  settings.validate();
  std::error_code ec;
  if (!fs::exists(file, ec)) throw fileError(file, "does not exist");
  if (fs::is_directory(file, ec)) throw fileError(file, "is a directory, not a mesh or point cloud");
  if (fs::file_size(file, ec) == 0 || ec) throw fileError(file, "is empty");
  const std::string ext = lowerExtension(file);
  // PCL and Assimp trust these headers (and crash on files that lie): the layout is checked first.
  if (ext == ".pcd") file_formats::checkPcdLayout(file.string(), readBytes(file));
  if (ext == ".ply") {
    const std::string bytes = readBytes(file);
    const file_formats::PlyLayout ply = file_formats::checkPlyLayout(file.string(), bytes);
    // Assimp's triangulation asserts (aborts) on faces of fewer than 3 corners, and its binary
    // reader skips a '\n' that begins the body (then misreads every row into such faces).
    if (ply.faces > 0 && ply.min_face_corners < 3)
      throw fileError(file, "has a face of " + std::to_string(ply.min_face_corners) + " corners (at least 3)");
    if (ply.faces > 0 && ply.binary && ply.body_offset < bytes.size() && bytes[ply.body_offset] == '\n')
      throw fileError(file, "has a binary body that starts with byte 0x0a, which Assimp's PLY reader skips "
                            "(it would misread the mesh)");
  }
  Loaded loaded;
  if (ext == ".pcd") {
    loaded.points = loadPcd(file);
  } else if (ext == ".ply" && !plyHasFaces(file)) {
    loaded.points = loadPlyPoints(file);
  } else if (ext == ".stl" || ext == ".obj" || ext == ".ply") {
    loaded = loadWithAssimp(file);
  } else {
    throw fileError(file, "has an unsupported extension '" + ext + "' (use .stl, .obj, .ply or .pcd)");
  }
  return placedWorld(file, std::move(loaded), settings);
}

World World::fromCloud(const fs::path& source, std::vector<Eigen::Vector3d> points, const WorldSettings& settings,
                       const Eigen::Vector3d& file_origin) {
  settings.validate();
  Loaded loaded;
  loaded.points = std::move(points);
  World world = placedWorld(source, std::move(loaded), settings);
  world.file_origin_ = file_origin;
  return world;
}

void World::exportMesh(const fs::path& file) const {
  const std::string ext = lowerExtension(file);
  if (ext != ".ply" && ext != ".obj")
    throw std::invalid_argument("sim_world: cannot export a mesh as '" + file.string() + "' (use .ply or .obj)");
  file_formats::writeFileAtomicallyByName(file, [&](const fs::path& tmp) {
    if (ext == ".ply") writeMeshPly(impl_->mesh, tmp);
    else writeMeshObj(impl_->mesh, tmp);
  });
}

void World::exportGroundTruth(const fs::path& file, double per_m2) const {
  if (lowerExtension(file) != ".pcd")
    throw std::invalid_argument("sim_world: ground truth is written as .pcd, not '" + file.string() + "'");
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (const auto& p : surfaceSamples(per_m2, 0))
    cloud.push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
  file_formats::writeFileAtomicallyByName(file, [&](const fs::path& tmp) {
    if (pcl::io::savePCDFileBinary(tmp.string(), cloud) != 0)
      throw std::runtime_error("sim_world: could not write '" + file.string() + "'");
  });
}

}  // namespace sim_world
