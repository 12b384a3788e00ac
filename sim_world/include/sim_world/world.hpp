#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sim_world/mesh.hpp"
#include "sim_world/world_settings.hpp"

namespace sim_world {

/// One ray of a batch cast.
struct RayQuery {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  ///< unit length
  double max_range = 0.0;                                ///< m
};

/// Where a ray passes through the world's surface, and which way.
struct SurfaceCrossing {
  double range = 0.0;  ///< m from the ray's origin
  bool entering = false;  ///< true: from free space into solid (the face looks at the ray)
};

/// The ground truth the vehicle flies in: a triangle mesh in metres, the mission's bounding
/// box, a home position, and an Embree scene over the mesh (BVH built once, on construction).
/// Copies share the immutable scene, so a World is cheap to pass around and safe to query from
/// several threads at once.
class World {
 public:
  /// One of catalog()'s worlds, generated from `seed` (same seed, same world), with its own
  /// home unless `home` is given. Throws std::invalid_argument naming the valid names for an
  /// unknown one.
  static World procedural(const std::string& name, unsigned seed, std::optional<Eigen::Vector3d> home = {});

  /// A mesh file (.stl ascii/binary, .obj, .ply with faces) or a point-cloud map (.pcd, .ply
  /// without faces: every occupied voxel of `settings.cloud_voxel_m` becomes a small solid
  /// cube), turned and scaled into the world's frame by `settings` (up axis, units, scale),
  /// in the settings' box or the derived one, with their ground slab and home. Throws
  /// std::runtime_error naming the file when it is missing, empty or broken; std::invalid_argument
  /// for bad settings (WorldSettings::validate) and a home outside the derived box.
  /// See hasSolidInteriors() for what an open mesh means.
  static World fromFile(const std::filesystem::path& file, const WorldSettings& settings = {});

  /// A point-cloud map already read (by a reader of a format this module does not parse,
  /// such as mapping's LAS/LAZ reader) from `source`, which names the world and its errors:
  /// every occupied voxel becomes a small solid cube, placed by `settings`, as in fromFile.
  /// `file_origin` is where the points' origin lies in the file's coordinates (a georeferenced
  /// cloud is read shifted to its centre: mapping::LoadedCloud::shift); fileOrigin() keeps it.
  static World fromCloud(const std::filesystem::path& source, std::vector<Eigen::Vector3d> points,
                         const WorldSettings& settings = {},
                         const Eigen::Vector3d& file_origin = Eigen::Vector3d::Zero());

  /// A world of the given triangles. Without `box`: the mesh bounds. A `home` outside the box
  /// is refused (std::invalid_argument). `solid_interiors` says
  /// that the mesh is made of closed, outward-oriented shapes and terrain surfaces (as the
  /// procedural worlds are), so that crossing parity tells solid from free space; if false,
  /// insideSolid() is always false and only surfaces count for collisions and ground truth.
  static World fromMesh(std::string name, TriangleMesh mesh,
                        std::optional<Eigen::AlignedBox3d> box = {},
                        std::optional<Eigen::Vector3d> home = {}, bool solid_interiors = true);

  const std::string& name() const;
  const Eigen::AlignedBox3d& box() const;
  const TriangleMesh& mesh() const;

  /// Where a mission takes off and lands, on the ground. Procedural worlds: (min.x + 4,
  /// min.y + 4) on the ground, with a column of at least 5 m radius free of obstacles up to the
  /// box top (the indoor worlds and FUEL's scenes fuel_bridge and fuel_maze: a free spot in
  /// their corner). Other worlds: the home given, else defaultHome() for the default vehicle
  /// (start.hpp), else (no spot fits it) that corner on the box floor. A mission checks it
  /// against its own vehicle (freeStart) before it flies.
  const Eigen::Vector3d& homePosition() const;
  /// The file coordinates of the points' origin before the settings turned and scaled them
  /// (fromCloud's file_origin); zero for every other world. The outputs carry it, so that a
  /// georeferenced world's positions can be put back into its CRS.
  const Eigen::Vector3d& fileOrigin() const;

  /// Range to the first surface along `unit_dir` within `max_range`, if any.
  std::optional<double> raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& unit_dir,
                                double max_range) const;
  /// Many rays at once, on up to `threads` threads: range of each, or +infinity for no hit.
  std::vector<double> raycast(const std::vector<RayQuery>& rays, unsigned threads = 2) const;
  /// Every surface crossing along a ray within `max_range`, nearest first.
  std::vector<SurfaceCrossing> crossings(const Eigen::Vector3d& origin,
                                         const Eigen::Vector3d& unit_dir, double max_range) const;
  /// Whether `p` lies inside a closed solid or below a terrain surface (crossing parity
  /// upwards). Always false for a world without solid interiors.
  bool insideSolid(const Eigen::Vector3d& p) const;
  /// Procedural and point-cloud worlds: true. Mesh files: true when the mesh is watertight and
  /// consistently oriented (every edge shared by exactly two triangles, in opposite directions).
  bool hasSolidInteriors() const;

  /// Distance from `p` to the nearest surface, or `search_radius` if none is nearer.
  double clearance(const Eigen::Vector3d& p, double search_radius) const;
  /// Whether a sphere (the vehicle's shape) touches the exact geometry or lies inside a solid.
  bool collides(const Eigen::Vector3d& centre, double radius) const;

  /// Points spread uniformly over the surface that is visible from free space (faces buried
  /// inside other solids or below the terrain are left out), `per_m2` on average.
  std::vector<Eigen::Vector3d> surfaceSamples(double per_m2, unsigned seed) const;

  /// The mesh as .ply (binary) or .obj, chosen by extension; written atomically.
  void exportMesh(const std::filesystem::path& file) const;
  /// surfaceSamples(per_m2, 0) as a binary .pcd (PointXYZ); written atomically.
  void exportGroundTruth(const std::filesystem::path& file, double per_m2) const;

  struct Impl;

 private:
  explicit World(std::shared_ptr<const Impl> impl);
  std::shared_ptr<const Impl> impl_;
  Eigen::Vector3d file_origin_ = Eigen::Vector3d::Zero();
};

}  // namespace sim_world
