#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>

namespace sim_world {

/// The axis of a world file that points up. Users' meshes come Y-up (glTF, many modelling
/// tools) as often as Z-up (ENU, most robotics tools).
enum class UpAxis { PlusX, MinusX, PlusY, MinusY, PlusZ, MinusZ };

/// The length unit of a world file's coordinates.
enum class LengthUnit { Metre, Centimetre, Millimetre };

/// How a world file becomes the world a mission flies in, and where it starts. The mission
/// YAML's section `world`, the options of `nbv explore`, and a sidecar NAME.yaml beside the
/// file NAME.ext set them (mission/world_loading.hpp). Box and home are in the world's frame:
/// metres, z up, after up_axis, units and scale are applied.
struct WorldSettings {
  UpAxis up_axis = UpAxis::PlusZ;        ///< the file's axis that becomes +z (a right-handed turn)
  LengthUnit units = LengthUnit::Metre;  ///< the file's unit; its coordinates become metres
  double scale = 1.0;                    ///< a further factor on every coordinate, > 0
  /// The mission box, m; none: the mesh's bounds, box_margin_m wider on every side and above
  /// its highest point, the floor on its lowest point. Both corners or neither.
  std::optional<Eigen::Vector3d> box_min, box_max;
  double box_margin_m = 2.0;  ///< the derived box's margin around and above the mesh, m, >= 0
  /// Where the mission takes off and lands, on the ground, m; none: the free spot nearest the
  /// box's (min.x + 4, min.y + 4) corner (start.hpp, defaultHome).
  std::optional<Eigen::Vector3d> home;
  /// Adds a ground slab (0.5 m thick, past the box's sides) whose top is the box floor: for
  /// meshes without ground, so that the floor is seen, counted and collided with.
  bool floor = false;
  /// A home (given or default) where the vehicle does not fit is moved to the nearest free
  /// start within this distance, m; none that near: the run is refused. 0: never moved.
  double home_search_radius_m = 3.0;
  /// Point-cloud worlds (.pcd, .ply without faces): every occupied voxel of this edge becomes
  /// a solid cube, m (>= 1 mm).
  double cloud_voxel_m = 0.2;

  /// The box given by box_min and box_max, if both are.
  std::optional<Eigen::AlignedBox3d> box() const;
  /// Throws std::invalid_argument naming the field and its value: scale <= 0, a negative
  /// margin or search radius, only one box corner, an empty box, a home outside the box.
  void validate() const;
};

/// The rotation that takes a file's `up` axis to +z.
Eigen::Matrix3d upAxisRotation(UpAxis up);
/// Metres per unit.
double metresPer(LengthUnit unit);

/// The sidecar of a world file: NAME.yaml beside NAME.ext.
std::filesystem::path sidecarPath(const std::filesystem::path& world_file);

}  // namespace sim_world
