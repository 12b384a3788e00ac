#include "sim_world/world_settings.hpp"

#include <cmath>
#include <stdexcept>

#include "describe.hpp"

namespace sim_world {

namespace {

void requireNonNegative(double v, const char* field) {
  if (!(v >= 0.0) || !std::isfinite(v))
    throw std::invalid_argument(std::string(field) + " must be >= 0, got " + std::to_string(v));
}

}  // namespace

std::optional<Eigen::AlignedBox3d> WorldSettings::box() const {
  if (!box_min || !box_max) return std::nullopt;
  return Eigen::AlignedBox3d(*box_min, *box_max);
}

void WorldSettings::validate() const {
  if (!(scale > 0.0) || !std::isfinite(scale))
    throw std::invalid_argument("scale must be > 0, got " + std::to_string(scale));
  requireNonNegative(box_margin_m, "box_margin_m");
  requireNonNegative(home_search_radius_m, "home_search_radius_m");
  // Voxel indices of points within 1e6 m must fit an int.
  if (!(cloud_voxel_m >= 1e-3) || !std::isfinite(cloud_voxel_m))
    throw std::invalid_argument("cloud_voxel_m must be at least 0.001 (1 mm), got " + std::to_string(cloud_voxel_m));
  if (box_min.has_value() != box_max.has_value())
    throw std::invalid_argument(std::string(box_min ? "box_min_m" : "box_max_m") + " is given without " +
                                (box_min ? "box_max_m" : "box_min_m") + ": give both corners of the box, or neither");
  if (const auto b = box()) {
    if (!(b->min().array() < b->max().array()).all())
      throw std::invalid_argument("box_min_m " + describe(*box_min) + " must be below box_max_m " + describe(*box_max) +
                                  " on every axis");
    if (home && !b->contains(*home))
      throw std::invalid_argument("home_m " + describe(*home) + " lies outside the box box_min_m " + describe(*box_min) +
                                  " - box_max_m " + describe(*box_max));
  }
}

Eigen::Matrix3d upAxisRotation(UpAxis up) {
  Eigen::Matrix3d r;
  switch (up) {
    case UpAxis::PlusZ: r.setIdentity(); break;
    case UpAxis::MinusZ: r << 1, 0, 0, 0, -1, 0, 0, 0, -1; break;  // half a turn about x
    case UpAxis::PlusY: r << 1, 0, 0, 0, 0, -1, 0, 1, 0; break;    // a quarter turn about x
    case UpAxis::MinusY: r << 1, 0, 0, 0, 0, 1, 0, -1, 0; break;
    case UpAxis::PlusX: r << 0, 0, -1, 0, 1, 0, 1, 0, 0; break;    // a quarter turn about y
    case UpAxis::MinusX: r << 0, 0, 1, 0, 1, 0, -1, 0, 0; break;
  }
  return r;
}

double metresPer(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::Centimetre: return 0.01;
    case LengthUnit::Millimetre: return 0.001;
    case LengthUnit::Metre: break;
  }
  return 1.0;
}

std::filesystem::path sidecarPath(const std::filesystem::path& world_file) {
  std::filesystem::path p = world_file;
  return p.replace_extension(".yaml");
}

}  // namespace sim_world
