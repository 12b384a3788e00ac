// Georeferenced clouds (issue 33): a survey's CRS placed in the local ENU frame through PROJ,
// checked against published control values, an independent projection (GeographicLib), and
// PROJ's own transformation of the same points over a 1 km tile.
#include <GeographicLib/Geodesic.hpp>
#include <GeographicLib/TransverseMercator.hpp>
#include <GeographicLib/UTMUPS.hpp>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <proj.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "flight_plan/georeference.hpp"

namespace {

using flight_plan::Georeference;
using flight_plan::GeodeticPosition;
using ::testing::HasSubstr;

/// Metres between two WGS-84 positions (horizontal), and the height difference.
double metresApart(double lat1, double lon1, double lat2, double lon2) {
  double s12 = 0.0;
  GeographicLib::Geodesic::WGS84().Inverse(lat1, lon1, lat2, lon2, s12);
  return s12;
}

/// PROJ's own transformation of file coordinates to WGS-84 (lat, lon), as any PROJ user
/// would write it: proj_create_crs_to_crs, axes normalised.
class ProjReference {
 public:
  explicit ProjReference(const char* crs) : c_(proj_context_create()) {
    proj_log_level(c_, PJ_LOG_NONE);
    PJ* raw = proj_create_crs_to_crs(c_, crs, "EPSG:4326", nullptr);
    op_ = proj_normalize_for_visualization(c_, raw);
    proj_destroy(raw);
  }
  ~ProjReference() {
    proj_destroy(op_);
    proj_context_destroy(c_);
  }
  Eigen::Vector2d latLon(double x, double y) const {
    const PJ_COORD r = proj_trans(op_, PJ_FWD, proj_coord(x, y, 0, 0));
    return {r.xy.y, r.xy.x};
  }

 private:
  PJ_CONTEXT* c_;
  PJ* op_;
};

/// The largest horizontal and vertical distance over a `side` m tile around `centre`
/// (file units per metre `unit`) between our path — points shifted, stored in float as the
/// loader does, moved to local ENU, read back through the frame — and PROJ's own
/// transformation; also the error of taking the shifted grid itself as the ENU frame.
struct TileError {
  double ours_m = 0.0, height_m = 0.0, grid_as_enu_m = 0.0;
};
TileError tileError(const char* crs, const Eigen::Vector3d& centre, double side, double unit) {
  const Georeference g(crs, {std::round(centre.x()), std::round(centre.y()), 0.0});
  const ProjReference proj(crs);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.5 * side / unit, 0.5 * side / unit), h(0.0, 60.0 / unit);
  std::vector<Eigen::Vector3d> file;
  for (int k = 0; k < 400; ++k) file.push_back(centre + Eigen::Vector3d(u(rng), u(rng), h(rng)));
  const Eigen::Vector3d shift(std::round(centre.x()), std::round(centre.y()), 0.0);
  std::vector<Eigen::Vector3f> local;
  for (const auto& p : file) local.push_back((p - shift).cast<float>());
  g.toLocal(local, shift);
  TileError e;
  for (std::size_t k = 0; k < file.size(); ++k) {
    const GeodeticPosition ours = g.frame().toGeodetic(local[k].cast<double>());
    const Eigen::Vector2d ref = proj.latLon(file[k].x(), file[k].y());
    e.ours_m = std::max(e.ours_m, metresApart(ours.lat, ours.lon, ref.x(), ref.y()));
    e.height_m = std::max(e.height_m, std::abs(ours.alt - file[k].z() * unit));
    const GeodeticPosition grid = g.frame().toGeodetic((file[k] - shift) * unit);
    e.grid_as_enu_m = std::max(e.grid_as_enu_m, metresApart(grid.lat, grid.lon, ref.x(), ref.y()));
  }
  return e;
}

}  // namespace

TEST(Georeference, RdNewOriginAgainstItsPublishedControlValues) {
  // Amersfoort, the origin of RD New: 155 000, 463 000 ↔ 52.15517440 N, 5.38720621 E (ETRS89,
  // RDNAPTRANS). PROJ without the RDNAPTRANS grid uses a 7-parameter transformation whose
  // stated accuracy is 1 m; the position must lie within it.
  const Georeference g("EPSG:28992", {155000.0, 463000.0, 0.0});
  const GeodeticPosition o = g.frame().origin();
  EXPECT_GT(g.accuracyM(), 0.0);
  EXPECT_LT(metresApart(o.lat, o.lon, 52.15517440, 5.38720621), g.accuracyM());
  EXPECT_THAT(g.crsName(), HasSubstr("RD New"));
  EXPECT_THAT(g.transformation(), HasSubstr("Amersfoort to WGS 84"));
  // The projection itself is exact: the origin is 52°09'22.178" N, 5°23'15.500" E on Bessel.
  PJ_CONTEXT* c = proj_context_create();
  PJ* raw = proj_create_crs_to_crs(c, "EPSG:28992", "EPSG:4289", nullptr);
  PJ* rd = proj_normalize_for_visualization(c, raw);
  const PJ_COORD r = proj_trans(rd, PJ_FWD, proj_coord(155000.0, 463000.0, 0, 0));
  EXPECT_NEAR(r.xy.y, 52.0 + 9.0 / 60 + 22.178 / 3600, 1e-7);
  EXPECT_NEAR(r.xy.x, 5.0 + 23.0 / 60 + 15.500 / 3600, 1e-7);
  proj_destroy(rd);
  proj_destroy(raw);
  proj_context_destroy(c);
}

TEST(Georeference, UtmAgainstSnydersPublishedExample) {
  // Snyder, Map Projections - A Working Manual (USGS PP 1395), the ellipsoidal transverse
  // Mercator example: 40°30' N, 73°30' W on Clarke 1866 in UTM zone 18 is x = 127 106.5 m
  // (E = 627 106.5 m with the false easting), y = 4 484 124.4 m. NAD27 / UTM 18N to NAD27:
  PJ_CONTEXT* c = proj_context_create();
  PJ* raw = proj_create_crs_to_crs(c, "EPSG:26718", "EPSG:4267", nullptr);
  PJ* utm = proj_normalize_for_visualization(c, raw);
  const PJ_COORD r = proj_trans(utm, PJ_FWD, proj_coord(627106.5, 4484124.4, 0, 0));
  EXPECT_LT(metresApart(r.xy.y, r.xy.x, 40.5, -73.5), 0.1);  // published to 0.1 m
  proj_destroy(utm);
  proj_destroy(raw);
  proj_context_destroy(c);
}

TEST(Georeference, UtmAgreesWithGeographicLibsIndependentProjection) {
  const Georeference g("EPSG:32632", {500000.0, 5500000.0, 0.0});
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(500000, 5500000, 0), Eigen::Vector3d(520345.67, 5489012.34, 123.4),
                                  Eigen::Vector3d(699999.0, 5600000.0, 5.0)}) {
    double lat = 0, lon = 0;
    GeographicLib::UTMUPS::Reverse(32, true, p.x(), p.y(), lat, lon);
    const GeodeticPosition ours = g.frame().toGeodetic(g.toLocal(p));
    EXPECT_LT(metresApart(ours.lat, ours.lon, lat, lon), 1e-3) << p.transpose();
    EXPECT_NEAR(ours.alt, p.z(), 1e-3);
  }
}

TEST(Georeference, StatePlaneInUsSurveyFeetAgreesWithGeographicLib) {
  // NAD83 / New York East (ftUS), EPSG:2260: transverse Mercator on GRS80, 38°50' N,
  // 74°30' W, k0 = 1 − 1/10 000, false easting 150 000 m. PROJ's NAD83 → WGS 84 here is the
  // null transformation (stated accuracy 4 m), so latitude and longitude are NAD83's.
  const double ft = 1200.0 / 3937.0;
  const Georeference g("EPSG:2260", {637000.0, 849000.0, 0.0});
  EXPECT_DOUBLE_EQ(g.verticalUnitM(), ft);
  const GeographicLib::TransverseMercator tm(6378137.0, 1 / 298.257222101, 0.9999);
  double x0 = 0, y0 = 0;
  tm.Forward(-74.5, 38.0 + 50.0 / 60, -74.5, x0, y0);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(637000, 849000, 0), Eigen::Vector3d(640280.0, 845720.0, 328.0)}) {
    double lat = 0, lon = 0;
    tm.Reverse(-74.5, p.x() * ft - 150000.0, p.y() * ft + y0, lat, lon);
    const GeodeticPosition ours = g.frame().toGeodetic(g.toLocal(p));
    EXPECT_LT(metresApart(ours.lat, ours.lon, lat, lon), 1e-3) << p.transpose();
    EXPECT_NEAR(ours.alt, p.z() * ft, 1e-3) << "heights in metres";
  }
}

// The 1 cm requirement over a survey tile: point by point through PROJ it holds to well under
// a millimetre (the float residuals' rounding); taking the shifted grid as ENU does not
// (convergence and scale factor: decimetres at the tile's edge). docs/benchmarks.md records
// the figures this prints.
TEST(Georeference, ExportsAgreeWithProjOverAOneKilometreTile) {
  const struct {
    const char* crs;
    Eigen::Vector3d centre;
    double unit;
  } cases[] = {{"EPSG:28992", {121900.0, 487400.0, 0.0}, 1.0},
               {"EPSG:32632", {690000.0, 5350000.0, 0.0}, 1.0},
               {"EPSG:2260", {637000.0, 849000.0, 0.0}, 1200.0 / 3937.0}};
  for (const auto& c : cases) {
    const TileError e = tileError(c.crs, c.centre, 1000.0, c.unit);
    std::printf("georeference %s: 1 km tile, worst horizontal %.2e m, height %.2e m; shifted grid as ENU %.3f m\n",
                c.crs, e.ours_m, e.height_m, e.grid_as_enu_m);
    EXPECT_LT(e.ours_m, 1e-3) << c.crs;
    EXPECT_LT(e.height_m, 1e-3) << c.crs;
    EXPECT_GT(e.grid_as_enu_m, 0.01) << c.crs << ": the grid is not an ENU frame";
  }
}

TEST(Georeference, VerticalDatumsArePlacedOrNamed) {
  // EGM96 heights are above mean sea level already.
  const Georeference egm("EPSG:32632+5773", {500000.0, 5500000.0, 0.0});
  EXPECT_THAT(egm.verticalDatum()->name(), HasSubstr("EGM96"));
  EXPECT_NEAR(egm.verticalDatum()->egm96Height({49.65, 9.0, 42.0}), 42.0, 1e-6);
  // NAP needs the RDNAPTRANS geoid grid, which proj-data does not ship: the error names both.
  const Georeference nap("EPSG:28992+5709", {121900.0, 487400.0, 0.0});
  EXPECT_THAT(nap.verticalDatum()->name(), HasSubstr("NAP"));
  try {
    nap.verticalDatum()->egm96Height(nap.frame().origin());
    ADD_FAILURE() << "NAP placed without its grid";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("NAP height"));
    EXPECT_THAT(e.what(), HasSubstr("nlgeo2018"));
  }
  const Georeference none("EPSG:28992", {121900.0, 487400.0, 0.0});
  EXPECT_THROW(none.verticalDatum()->egm96Height(none.frame().origin()), std::invalid_argument);
  // EGM96 above the ellipsoid: 17.16 m at 0° N 0° E (NGA), about 43 m over the Netherlands.
  EXPECT_NEAR(flight_plan::egm96Undulation(0.0, 0.0), 17.16, 0.05);
}

TEST(Georeference, UnknownOrUnsupportedCrsIsAClearError) {
  const Eigen::Vector3d o(0, 0, 0);
  const auto expectError = [&](const std::string& crs, const std::string& what) {
    try {
      Georeference g(crs, o);
      ADD_FAILURE() << crs << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr(crs.substr(0, 20)));
      EXPECT_THAT(e.what(), HasSubstr(what));
    }
  };
  expectError("EPSG:999999", "PROJ does not know it");
  expectError("not a crs at all", "PROJ does not know it");
  expectError("EPSG:4978", "not a projected or geographic 2-D CRS");  // geocentric
  expectError("EPSG:5709", "not a projected or geographic 2-D CRS");  // a vertical CRS alone
}

TEST(Georeference, GeographicCoordinatesAreLongitudeThenLatitude) {
  // A cloud in WGS 84 degrees (x = longitude, y = latitude, as text and LAS files hold them).
  const Georeference g("EPSG:4326", {5.0, 52.0, 0.0});
  EXPECT_NEAR(g.frame().origin().lat, 52.0, 1e-12);
  EXPECT_NEAR(g.frame().origin().lon, 5.0, 1e-12);
  const Eigen::Vector3d east = g.toLocal({5.001, 52.0, 10.0});
  EXPECT_NEAR(east.x(), metresApart(52.0, 5.0, 52.0, 5.001), 1e-3);
  EXPECT_NEAR(east.y(), 0.0, 1e-3);
  EXPECT_NEAR(east.z(), 10.0, 0.01);
}
