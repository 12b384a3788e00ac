#pragma once
// Private: the state behind sim_world::World, shared by world.cpp, world_io.cpp and procedural.cpp.
#include <embree3/rtcore.h>

#include <memory>
#include <string>
#include <vector>

#include "sim_world/world.hpp"

namespace sim_world {

struct World::Impl {
  std::string name;
  Eigen::AlignedBox3d box;
  Eigen::Vector3d home = Eigen::Vector3d::Zero();
  TriangleMesh mesh;
  std::vector<Eigen::Vector3d> unit_normals;  // one per triangle, outward
  bool solid_interiors = true;
  std::shared_ptr<RTCDeviceTy> device;        // keeps the device alive as long as the scene
  RTCScene scene = nullptr;

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl();
};

/// Whether every edge is shared by exactly two triangles that run along it in opposite
/// directions: a closed, consistently oriented surface.
bool isWatertight(const TriangleMesh& mesh);

/// A procedural world's geometry and home position (procedural.cpp).
struct ProceduralScene {
  TriangleMesh mesh;
  Eigen::AlignedBox3d box;
  Eigen::Vector3d home;
};
ProceduralScene buildProceduralScene(const std::string& name, unsigned seed);
/// FUEL's benchmark scenes at their boxes' size (fuel_scenes.cpp).
ProceduralScene fuelBridge(unsigned seed);
ProceduralScene fuelMaze(unsigned seed);

}  // namespace sim_world
