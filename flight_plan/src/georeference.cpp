#include "flight_plan/georeference.hpp"

#include <proj.h>
#include <proj_experimental.h>  // proj_create_compound_crs

#include <cmath>
#include <exception>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>

#include "file_formats/number_text.hpp"
#include "parallel/parallel_for.hpp"

namespace flight_plan {

namespace {

using file_formats::formatNumber;

struct ContextDeleter {
  void operator()(PJ_CONTEXT* c) const { proj_context_destroy(c); }
};
struct PjDeleter {
  void operator()(PJ* p) const { proj_destroy(p); }
};
struct ListDeleter {
  void operator()(PJ_OBJ_LIST* l) const { proj_list_destroy(l); }
};
struct FactoryDeleter {
  void operator()(PJ_OPERATION_FACTORY_CONTEXT* f) const { proj_operation_factory_context_destroy(f); }
};
using Context = std::unique_ptr<PJ_CONTEXT, ContextDeleter>;
using Pj = std::unique_ptr<PJ, PjDeleter>;

/// A PROJ context of its own (PROJ objects are not shared between threads), silent: failures
/// are reported by our errors, not PROJ's log.
Context newContext() {
  Context c(proj_context_create());
  proj_log_level(c.get(), PJ_LOG_NONE);
  return c;
}

std::string projError(PJ_CONTEXT* c) {
  const char* s = proj_context_errno_string(c, proj_context_errno(c));
  return s ? s : "unknown error";
}

/// The CRS as the user or the file wrote it, short enough for a message.
std::string quoted(const std::string& crs) {
  std::string s = crs.size() > 90 ? crs.substr(0, 87) + "..." : crs;
  for (char& ch : s)
    if (ch == '\n' || ch == '\r') ch = ' ';
  return "\"" + s + "\"";
}

std::string nameOf(const PJ* p) {
  const char* n = p ? proj_get_name(p) : nullptr;
  return n ? n : "unnamed";
}

/// Whether the CRS's first axis points north (latitude or northing first): PROJ's suggestion
/// wants coordinates in the CRS's own axis order.
bool northFirst(PJ_CONTEXT* c, const PJ* crs) {
  const Pj cs(proj_crs_get_coordinate_system(c, crs));
  const char* direction = nullptr;
  if (!cs || !proj_cs_get_axis_info(c, cs.get(), 0, nullptr, nullptr, &direction, nullptr, nullptr, nullptr, nullptr))
    return false;
  return direction && std::string(direction) == "north";
}

/// Metres per unit of the CRS's first axis (0 when it is not linear).
double linearUnit(PJ_CONTEXT* c, const PJ* crs) {
  const Pj cs(proj_crs_get_coordinate_system(c, crs));
  double factor = 0.0;
  if (!cs || !proj_cs_get_axis_info(c, cs.get(), 0, nullptr, nullptr, nullptr, &factor, nullptr, nullptr, nullptr))
    return 0.0;
  return factor;
}

/// The CRS beneath a BoundCRS (WKT1 with TOWGS84 reads as one); the CRS itself otherwise.
Pj baseCrs(PJ_CONTEXT* c, const PJ* crs) {
  if (proj_get_type(crs) == PJ_TYPE_BOUND_CRS) return Pj(proj_get_source_crs(c, crs));
  return Pj(proj_clone(c, crs));
}

bool isHorizontal(PJ_TYPE t) { return t == PJ_TYPE_PROJECTED_CRS || t == PJ_TYPE_GEOGRAPHIC_2D_CRS; }

/// The operations from `src` to `dst` PROJ can run here (grids present), best first.
std::unique_ptr<PJ_OBJ_LIST, ListDeleter> operations(PJ_CONTEXT* c, const PJ* src, const PJ* dst,
                                                    PROJ_GRID_AVAILABILITY_USE grids) {
  std::unique_ptr<PJ_OPERATION_FACTORY_CONTEXT, FactoryDeleter> f(proj_create_operation_factory_context(c, nullptr));
  proj_operation_factory_context_set_grid_availability_use(c, f.get(), grids);
  proj_operation_factory_context_set_spatial_criterion(c, f.get(), PROJ_SPATIAL_CRITERION_PARTIAL_INTERSECTION);
  return std::unique_ptr<PJ_OBJ_LIST, ListDeleter>(proj_create_operations(c, src, dst, f.get()));
}

/// The grids the best operations would need, for the message when none can run.
std::string missingGrids(PJ_CONTEXT* c, const PJ* src, const PJ* dst) {
  const auto all = operations(c, src, dst, PROJ_GRID_AVAILABILITY_IGNORED);
  std::string grids;
  const int n = all ? proj_list_get_count(all.get()) : 0;
  for (int k = 0; k < n && k < 3; ++k) {
    const Pj op(proj_list_get(c, all.get(), k));
    for (int g = 0; g < proj_coordoperation_get_grid_used_count(c, op.get()); ++g) {
      const char* name = nullptr;
      int available = 0;
      proj_coordoperation_get_grid_used(c, op.get(), g, &name, nullptr, nullptr, nullptr, nullptr, nullptr, &available);
      if (name && !available && grids.find(name) == std::string::npos) grids += std::string(grids.empty() ? "" : ", ") + name;
    }
  }
  return grids;
}

/// The best operation from src to dst at `at` (src's axis order) that is neither a ballpark
/// guess nor missing a grid; null when there is none.
Pj suggested(PJ_CONTEXT* c, const PJ* src, const PJ* dst, PJ_COORD at) {
  const auto ops = operations(c, src, dst, PROJ_GRID_AVAILABILITY_DISCARD_OPERATION_IF_MISSING_GRID);
  const int n = ops ? proj_list_get_count(ops.get()) : 0;
  if (n == 0) return nullptr;
  const int best = proj_get_suggested_operation(c, ops.get(), PJ_FWD, at);
  for (int k = best < 0 ? 0 : best; k < n; ++k) {
    Pj op(proj_list_get(c, ops.get(), k));
    if (!proj_coordoperation_has_ballpark_transformation(c, op.get())) return op;
  }
  return nullptr;
}

Pj createCrs(PJ_CONTEXT* c, const char* definition) { return Pj(proj_create(c, definition)); }

PJ_COORD geographic(double lat, double lon, double h) { return proj_coord(lat, lon, h, 0.0); }  // EPSG:4326 order

/// No vertical CRS: the heights' datum is unknown.
class UnnamedDatum final : public VerticalDatum {
 public:
  explicit UnnamedDatum(std::string crs) : crs_(std::move(crs)) {}
  std::string name() const override { return "none named (the CRS " + crs_ + " has no vertical part)"; }
  double egm96Height(const GeodeticPosition&) const override {
    throw std::invalid_argument(
        "absolute altitudes need the cloud's vertical datum, but its CRS " + crs_ +
        " names none: give the CRS with its vertical part (--crs EPSG:horizontal+vertical, e.g. "
        "EPSG:28992+5709) or set export.altitude_frame: relative_to_home");
  }

 private:
  std::string crs_;
};

/// A vertical CRS that PROJ names; the transformation to EGM96 is found once, at the origin.
class ProjDatum final : public VerticalDatum {
 public:
  ProjDatum(PJ_CONTEXT* c, PJ* vertical, const GeodeticPosition& origin)
      : context_(newContext()), name_(nameOf(vertical)) {
    const Pj wgs84(createCrs(c, "EPSG:4326")), egm96(createCrs(c, "EPSG:4326+5773"));
    const Pj src(proj_create_compound_crs(c, "WGS 84 + file heights", wgs84.get(), vertical));
    if (!src || !egm96) {
      unavailable_ = "PROJ could not combine it with WGS 84: " + projError(c);
      return;
    }
    if (Pj op = suggested(c, src.get(), egm96.get(), geographic(origin.lat, origin.lon, origin.alt))) {
      op_ = Pj(proj_clone(context_.get(), op.get()));
      return;
    }
    const std::string grids = missingGrids(c, src.get(), egm96.get());
    unavailable_ = grids.empty() ? "PROJ knows no transformation from it to EGM96 height here"
                                 : "PROJ's transformation to EGM96 height needs the grid(s) " + grids +
                                       ", not installed (proj-data does not ship them)";
  }
  std::string name() const override { return name_; }
  double egm96Height(const GeodeticPosition& p) const override {
    if (!unavailable_.empty())
      throw std::invalid_argument("absolute altitudes need the cloud's vertical datum \"" + name_ +
                                  "\" placed against EGM96, and PROJ cannot place it: " + unavailable_ +
                                  "; set export.altitude_frame: relative_to_home, or convert the heights");
    const std::lock_guard<std::mutex> lock(mutex_);
    const PJ_COORD r = proj_trans(op_.get(), PJ_FWD, geographic(p.lat, p.lon, p.alt));
    if (!std::isfinite(r.xyz.z))
      throw std::invalid_argument("PROJ could not transform the height at " + formatNumber(p.lat) + ", " +
                                  formatNumber(p.lon) + " from \"" + name_ + "\" to EGM96");
    return r.xyz.z;
  }

 private:
  Context context_;
  std::string name_;
  Pj op_;
  std::string unavailable_;
  mutable std::mutex mutex_;
};

}  // namespace

double egm96Undulation(double lat, double lon) {
  thread_local Context c = newContext();
  thread_local Pj op;
  if (!op) {
    const Pj src(createCrs(c.get(), "EPSG:4326+5773")), dst(createCrs(c.get(), "EPSG:4979"));
    op = suggested(c.get(), src.get(), dst.get(), geographic(lat, lon, 0.0));
    if (!op)
      throw std::runtime_error("PROJ cannot place EGM96 heights on the WGS-84 ellipsoid: the EGM96 grid "
                               "(us_nga_egm96_15.tif, Debian's proj-data) is missing");
  }
  const PJ_COORD r = proj_trans(op.get(), PJ_FWD, geographic(lat, lon, 0.0));
  if (!std::isfinite(r.xyz.z)) throw std::runtime_error("PROJ found no EGM96 undulation at " + formatNumber(lat) + ", " + formatNumber(lon));
  return r.xyz.z;
}

struct Georeference::Impl {
  Context context = newContext();
  Pj op;  ///< file CRS (horizontal) → EPSG:4326, axes normalised: (x, y) → (lon, lat)
  std::string crs_name, op_name;
  double accuracy = -1.0;
  double vertical_unit = 1.0;
  std::optional<LocalFrame> frame;
  std::shared_ptr<const VerticalDatum> vertical;

  /// lon, lat of a file position; throws when PROJ cannot transform it.
  Eigen::Vector2d lonLat(PJ* p, double x, double y) const {
    const PJ_COORD r = proj_trans(p, PJ_FWD, proj_coord(x, y, 0.0, 0.0));
    if (!std::isfinite(r.xy.x) || !std::isfinite(r.xy.y))
      throw std::invalid_argument("the point (" + formatNumber(x) + ", " + formatNumber(y) + ") of CRS \"" + crs_name +
                                  "\" cannot be transformed to WGS 84 by PROJ (outside the projection's domain)");
    return {r.xy.x, r.xy.y};
  }

  Eigen::Vector3d local(PJ* p, const Eigen::Vector3d& file) const {
    const Eigen::Vector2d ll = lonLat(p, file.x(), file.y());
    return frame->toLocal({ll.y(), ll.x(), file.z() * vertical_unit});
  }
};

Georeference::Georeference(const std::string& crs, const Eigen::Vector3d& file_origin, double vertical_unit_m)
    : impl_(std::make_unique<Impl>()) {
  PJ_CONTEXT* c = impl_->context.get();
  const auto fail = [&](const std::string& why) {
    throw std::invalid_argument("CRS " + quoted(crs) + ": " + why);
  };
  const Pj whole(createCrs(c, crs.c_str()));
  if (!whole) fail("PROJ does not know it (" + projError(c) + ")");
  if (!proj_is_crs(whole.get())) fail("not a coordinate reference system but a " + nameOf(whole.get()));
  const Pj base = baseCrs(c, whole.get());
  Pj horizontal, vertical;
  if (proj_get_type(base.get()) == PJ_TYPE_COMPOUND_CRS) {
    horizontal = baseCrs(c, Pj(proj_crs_get_sub_crs(c, base.get(), 0)).get());
    vertical = baseCrs(c, Pj(proj_crs_get_sub_crs(c, base.get(), 1)).get());
    if (!vertical || proj_get_type(vertical.get()) != PJ_TYPE_VERTICAL_CRS) fail("its second part is not a vertical CRS");
  } else {
    horizontal = Pj(proj_clone(c, base.get()));
  }
  if (!horizontal || !isHorizontal(proj_get_type(horizontal.get())))
    fail("\"" + nameOf(horizontal ? horizontal.get() : base.get()) +
         "\" is not a projected or geographic 2-D CRS (geocentric, 3-D, vertical-only and engineering CRSs are not "
         "supported)");
  impl_->crs_name = nameOf(whole.get());

  // The operation to WGS 84 that PROJ suggests at the origin (grids present), for every point.
  const Pj wgs84(createCrs(c, "EPSG:4326"));
  const bool swap = northFirst(c, horizontal.get());
  const PJ_COORD at = swap ? proj_coord(file_origin.y(), file_origin.x(), 0, 0) : proj_coord(file_origin.x(), file_origin.y(), 0, 0);
  // A BoundCRS carries its own TOWGS84: transform from it, not from its base.
  const PJ* source = proj_get_type(whole.get()) == PJ_TYPE_BOUND_CRS && !vertical ? whole.get() : horizontal.get();
  const Pj op = suggested(c, source, wgs84.get(), at);
  if (!op) {
    const std::string grids = missingGrids(c, source, wgs84.get());
    fail("PROJ knows no transformation to WGS 84 at the cloud's centre (" + formatNumber(file_origin.x()) + ", " +
         formatNumber(file_origin.y()) + ")" + (grids.empty() ? "" : ": it needs the grid(s) " + grids));
  }
  impl_->op = Pj(proj_normalize_for_visualization(c, op.get()));
  impl_->op_name = nameOf(op.get());
  impl_->accuracy = proj_coordoperation_get_accuracy(c, op.get());

  const double horizontal_unit = proj_get_type(horizontal.get()) == PJ_TYPE_PROJECTED_CRS ? linearUnit(c, horizontal.get()) : 1.0;
  impl_->vertical_unit = vertical ? linearUnit(c, vertical.get()) : vertical_unit_m > 0.0 ? vertical_unit_m : horizontal_unit;
  if (!(impl_->vertical_unit > 0.0)) fail("its heights have no linear unit");

  const Eigen::Vector2d ll = impl_->lonLat(impl_->op.get(), file_origin.x(), file_origin.y());
  const GeodeticOrigin origin{ll.y(), ll.x(), file_origin.z() * impl_->vertical_unit};
  impl_->frame.emplace(origin);
  if (vertical) {
    impl_->vertical = std::make_shared<ProjDatum>(c, vertical.get(), origin);
  } else {
    impl_->vertical = std::make_shared<UnnamedDatum>("\"" + impl_->crs_name + "\"");
  }
}

Georeference::~Georeference() = default;
Georeference::Georeference(Georeference&&) noexcept = default;
Georeference& Georeference::operator=(Georeference&&) noexcept = default;

const LocalFrame& Georeference::frame() const { return *impl_->frame; }
std::string Georeference::crsName() const { return impl_->crs_name; }
std::string Georeference::transformation() const { return impl_->op_name; }
double Georeference::accuracyM() const { return impl_->accuracy; }
std::shared_ptr<const VerticalDatum> Georeference::verticalDatum() const { return impl_->vertical; }
double Georeference::verticalUnitM() const { return impl_->vertical_unit; }

Eigen::Vector3d Georeference::toLocal(const Eigen::Vector3d& file) const { return impl_->local(impl_->op.get(), file); }

void Georeference::toLocal(std::vector<Eigen::Vector3f>& points, const Eigen::Vector3d& shift) const {
  std::mutex failed;
  std::exception_ptr error;
  parallel::parallelForChunks(points.size(), 0, [&](std::size_t begin, std::size_t end) {
    try {
      const Context c = newContext();  // a PROJ object per thread
      const Pj op(proj_clone(c.get(), impl_->op.get()));
      for (std::size_t k = begin; k < end; ++k)
        points[k] = impl_->local(op.get(), shift + points[k].cast<double>()).cast<float>();
    } catch (...) {
      const std::lock_guard<std::mutex> lock(failed);
      if (!error) error = std::current_exception();
    }
  });
  if (error) std::rethrow_exception(error);
}

Eigen::AlignedBox3d Georeference::toLocal(const Eigen::AlignedBox3d& file_box) const {
  Eigen::AlignedBox3d out;
  for (int corner = 0; corner < 8; ++corner) out.extend(toLocal(file_box.corner(Eigen::AlignedBox3d::CornerType(corner))));
  return out;
}

}  // namespace flight_plan
