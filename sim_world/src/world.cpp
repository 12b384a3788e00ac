#include <algorithm>
#include <cmath>
#include <mutex>
#include <random>
#include <stdexcept>
#include <thread>
#include <unordered_map>

#include "describe.hpp"
#include "sim_world/start.hpp"
#include "world_impl.hpp"

namespace sim_world {

namespace {

// One Embree device per process: creating one costs milliseconds and spawns its build threads.
std::shared_ptr<RTCDeviceTy> sharedDevice() {
  static std::mutex mutex;
  static std::weak_ptr<RTCDeviceTy> cached;
  std::lock_guard<std::mutex> lock(mutex);
  if (auto device = cached.lock()) return device;
  RTCDevice raw = rtcNewDevice(nullptr);
  if (!raw) throw std::runtime_error("sim_world: Embree could not create a device (error " +
                                     std::to_string(rtcGetDeviceError(nullptr)) + ")");
  std::shared_ptr<RTCDeviceTy> device(raw, [](RTCDevice d) { rtcReleaseDevice(d); });
  cached = device;
  return device;
}

void throwOnEmbreeError(RTCDevice device, const std::string& what) {
  const RTCError err = rtcGetDeviceError(device);
  if (err != RTC_ERROR_NONE)
    throw std::runtime_error("sim_world: Embree failed to " + what + " (error " +
                             std::to_string(static_cast<int>(err)) + ")");
}

RTCRayHit makeRayHit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_range) {
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(o.x());
  rh.ray.org_y = static_cast<float>(o.y());
  rh.ray.org_z = static_cast<float>(o.z());
  rh.ray.dir_x = static_cast<float>(d.x());
  rh.ray.dir_y = static_cast<float>(d.y());
  rh.ray.dir_z = static_cast<float>(d.z());
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = static_cast<float>(max_range);
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

// Context of a crossings() query: the filter records every candidate hit and rejects it, so
// traversal goes on to the far end of the ray.
struct CollectContext {
  RTCIntersectContext base;  // first member: Embree hands back a pointer to it
  std::vector<std::pair<float, unsigned>>* hits;
};

void collectHits(const RTCFilterFunctionNArguments* args) {
  const auto* ctx = reinterpret_cast<const CollectContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    ctx->hits->emplace_back(RTCRayN_tfar(args->ray, args->N, i),
                            RTCHitN_primID(args->hit, args->N, i));
    args->valid[i] = 0;
  }
}

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3d closestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                  const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

struct ClosestQuery {
  const World::Impl* world;
  Eigen::Vector3d p;
  double best;
};

bool closestCallback(RTCPointQueryFunctionArguments* args) {
  auto* q = static_cast<ClosestQuery*>(args->userPtr);
  const auto& m = q->world->mesh;
  const Eigen::Vector3i& t = m.triangles[args->primID];
  const double d = (closestOnTriangle(q->p, m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]) -
                    q->p).norm();
  if (d >= q->best) return false;
  q->best = d;
  args->query->radius = static_cast<float>(d);  // shrink the search to what is left to beat
  return true;
}

}  // namespace

World::Impl::~Impl() {
  if (scene) rtcReleaseScene(scene);
}

World::World(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}

bool isWatertight(const TriangleMesh& mesh) {
  std::unordered_map<std::uint64_t, int> directed;  // edge a->b: how many triangles run along it
  auto key = [](int a, int b) { return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b); };
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) ++directed[key(t[k], t[(k + 1) % 3])];
  for (const auto& [edge, count] : directed) {
    const auto back = directed.find(key(static_cast<int>(edge & 0xFFFFFFFFu), static_cast<int>(edge >> 32)));
    if (count != 1 || back == directed.end() || back->second != 1) return false;
  }
  return true;
}

World World::fromMesh(std::string name, TriangleMesh mesh, std::optional<Eigen::AlignedBox3d> box,
                      std::optional<Eigen::Vector3d> home, bool solid_interiors) {
  if (mesh.triangles.empty())
    throw std::invalid_argument("sim_world: world '" + name + "' has no triangles");
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      if (t[k] < 0 || t[k] >= static_cast<int>(mesh.vertices.size()))
        throw std::invalid_argument("sim_world: world '" + name + "' has a triangle index " +
                                    std::to_string(t[k]) + " out of range");
    }
  }
  for (const auto& v : mesh.vertices) {
    if (!v.allFinite())
      throw std::invalid_argument("sim_world: world '" + name + "' has a non-finite vertex");
  }
  auto impl = std::make_shared<Impl>();
  impl->name = std::move(name);
  impl->solid_interiors = solid_interiors;
  impl->box = box ? *box : mesh.bounds();
  if (impl->box.isEmpty())
    throw std::invalid_argument("sim_world: world '" + impl->name + "' has an empty box");
  impl->mesh = std::move(mesh);
  const auto& m = impl->mesh;
  impl->unit_normals.reserve(m.triangles.size());
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    const Eigen::Vector3d n = m.normal(i);
    impl->unit_normals.push_back(n.norm() > 0 ? Eigen::Vector3d(n.normalized()) : n);
  }

  impl->device = sharedDevice();
  RTCDevice device = impl->device.get();
  impl->scene = rtcNewScene(device);
  rtcSetSceneFlags(impl->scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
  rtcSetSceneBuildQuality(impl->scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                         RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                         m.vertices.size()));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0,
                                                            RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                                            m.triangles.size()));
  throwOnEmbreeError(device, "allocate the mesh of world '" + impl->name + "'");
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    for (int k = 0; k < 3; ++k) vb[3 * i + k] = static_cast<float>(m.vertices[i][k]);
  }
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    for (int k = 0; k < 3; ++k) ib[3 * i + k] = static_cast<unsigned>(m.triangles[i][k]);
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(impl->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(impl->scene);
  throwOnEmbreeError(device, "build the scene of world '" + impl->name + "'");

  World world(impl);
  if (home) {
    if (!impl->box.contains(*home)) {
      throw std::invalid_argument("sim_world: world '" + impl->name + "': home " + describe(*home) +
                                  " lies outside its box " + describe(impl->box.min()) + " - " +
                                  describe(impl->box.max()));
    }
    impl->home = *home;
  } else {
    try {
      impl->home = defaultHome(world, StartParams{});
    } catch (const std::invalid_argument&) {
      // No spot fits the default vehicle: the corner on the box floor, which a mission refuses.
      const Eigen::Vector3d size = impl->box.sizes();
      impl->home = impl->box.min() + Eigen::Vector3d(std::min(4.0, size.x() / 4), std::min(4.0, size.y() / 4), 0);
    }
  }
  return world;
}

World World::procedural(const std::string& name, unsigned seed, std::optional<Eigen::Vector3d> home) {
  ProceduralScene s = buildProceduralScene(name, seed);
  return fromMesh(name, std::move(s.mesh), s.box, home.value_or(s.home));
}

const std::string& World::name() const { return impl_->name; }
const Eigen::AlignedBox3d& World::box() const { return impl_->box; }
const TriangleMesh& World::mesh() const { return impl_->mesh; }
const Eigen::Vector3d& World::homePosition() const { return impl_->home; }
const Eigen::Vector3d& World::fileOrigin() const { return file_origin_; }

std::optional<double> World::raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& unit_dir,
                                     double max_range) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh = makeRayHit(origin, unit_dir, max_range);
  rtcIntersect1(impl_->scene, &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  return static_cast<double>(rh.ray.tfar);
}

std::vector<double> World::raycast(const std::vector<RayQuery>& rays, unsigned threads) const {
  std::vector<double> ranges(rays.size());
  auto work = [&](std::size_t begin, std::size_t end) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;  // sensor beams are ordered fans
    // Streams let Embree trace neighbouring beams together as packets.
    constexpr std::size_t kStream = 256;
    std::vector<RTCRayHit> stream(kStream);
    for (std::size_t first = begin; first < end; first += kStream) {
      const std::size_t m = std::min(kStream, end - first);
      for (std::size_t j = 0; j < m; ++j) {
        const RayQuery& r = rays[first + j];
        stream[j] = makeRayHit(r.origin, r.direction, r.max_range);
      }
      rtcIntersect1M(impl_->scene, &ctx, stream.data(), static_cast<unsigned>(m), sizeof(RTCRayHit));
      for (std::size_t j = 0; j < m; ++j) {
        ranges[first + j] = stream[j].hit.geomID == RTC_INVALID_GEOMETRY_ID
                                ? std::numeric_limits<double>::infinity()
                                : static_cast<double>(stream[j].ray.tfar);
      }
    }
  };
  // A thread costs tens of microseconds to start: only worth it for larger batches.
  constexpr std::size_t kMinRaysPerThread = 2048;
  const std::size_t n_threads =
      std::max<std::size_t>(1, std::min<std::size_t>(threads, rays.size() / kMinRaysPerThread));
  std::vector<std::thread> pool;
  const std::size_t chunk = (rays.size() + n_threads - 1) / n_threads;
  for (std::size_t t = 1; t < n_threads; ++t)
    pool.emplace_back(work, t * chunk, std::min(rays.size(), (t + 1) * chunk));
  work(0, std::min(rays.size(), chunk));
  for (auto& th : pool) th.join();
  return ranges;
}

std::vector<SurfaceCrossing> World::crossings(const Eigen::Vector3d& origin,
                                              const Eigen::Vector3d& unit_dir,
                                              double max_range) const {
  std::vector<std::pair<float, unsigned>> hits;
  CollectContext ctx;
  rtcInitIntersectContext(&ctx.base);
  ctx.base.filter = collectHits;
  ctx.hits = &hits;
  RTCRayHit rh = makeRayHit(origin, unit_dir, max_range);
  rtcIntersect1(impl_->scene, &ctx.base, &rh);
  // The BVH may reference a triangle twice (spatial splits): keep each triangle once.
  std::sort(hits.begin(), hits.end(),
            [](const auto& a, const auto& b) { return a.second < b.second; });
  hits.erase(std::unique(hits.begin(), hits.end(),
                         [](const auto& a, const auto& b) { return a.second == b.second; }),
             hits.end());
  std::sort(hits.begin(), hits.end());
  const auto& tris = impl_->mesh.triangles;
  auto shareVertex = [&](unsigned a, unsigned b) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (tris[a][i] == tris[b][j]) return true;
    return false;
  };
  std::vector<SurfaceCrossing> out;
  out.reserve(hits.size());
  unsigned last = 0;
  for (const auto& [t, prim] : hits) {
    const bool entering = impl_->unit_normals[prim].dot(unit_dir) < 0.0;
    // A ray through an edge or vertex hits every triangle there: one crossing of one surface.
    if (!out.empty() && out.back().entering == entering &&
        std::abs(out.back().range - t) <= 1e-5 * std::max(1.0, static_cast<double>(t)) &&
        shareVertex(last, prim))
      continue;
    out.push_back({static_cast<double>(t), entering});
    last = prim;
  }
  return out;
}

bool World::hasSolidInteriors() const { return impl_->solid_interiors; }

bool World::insideSolid(const Eigen::Vector3d& p) const {
  if (!impl_->solid_interiors) return false;
  // Going up from p, every exit of a solid not matched by an entry means p is inside one.
  const double reach = std::max(1.0, impl_->box.max().z() - p.z()) + impl_->box.sizes().norm();
  int depth = 0;
  for (const auto& c : crossings(p, Eigen::Vector3d::UnitZ(), reach)) depth += c.entering ? -1 : 1;
  return depth > 0;
}

double World::clearance(const Eigen::Vector3d& p, double search_radius) const {
  if (!(search_radius > 0.0))
    throw std::invalid_argument("sim_world::World::clearance: search_radius must be positive");
  RTCPointQuery query;
  query.x = static_cast<float>(p.x());
  query.y = static_cast<float>(p.y());
  query.z = static_cast<float>(p.z());
  query.radius = static_cast<float>(search_radius);
  query.time = 0.0f;
  RTCPointQueryContext ctx;
  rtcInitPointQueryContext(&ctx);
  ClosestQuery q{impl_.get(), p, search_radius};
  rtcPointQuery(impl_->scene, &query, &ctx, closestCallback, &q);
  return q.best;
}

bool World::collides(const Eigen::Vector3d& centre, double radius) const {
  return clearance(centre, radius) < radius || insideSolid(centre);
}

std::vector<Eigen::Vector3d> World::surfaceSamples(double per_m2, unsigned seed) const {
  if (!(per_m2 > 0.0) || !std::isfinite(per_m2))
    throw std::invalid_argument("sim_world::World::surfaceSamples: per_m2 must be positive, got " +
                                std::to_string(per_m2));
  const auto& m = impl_->mesh;
  std::vector<double> cdf(m.triangles.size());
  double total = 0.0;
  for (std::size_t i = 0; i < m.triangles.size(); ++i) cdf[i] = total += 0.5 * m.normal(i).norm();
  const auto n = static_cast<std::size_t>(std::llround(total * per_m2));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<Eigen::Vector3d> samples;
  samples.reserve(n);
  // Off the face by this much, a point of a visible face is in free space.
  constexpr double kProbe = 0.02;
  for (std::size_t k = 0; k < n; ++k) {
    const auto tri = static_cast<std::size_t>(
        std::upper_bound(cdf.begin(), cdf.end(), u01(rng) * total) - cdf.begin());
    const Eigen::Vector3i& t = m.triangles[std::min(tri, cdf.size() - 1)];
    const double r1 = std::sqrt(u01(rng)), r2 = u01(rng);
    const Eigen::Vector3d p = (1 - r1) * m.vertices[t[0]] + r1 * (1 - r2) * m.vertices[t[1]] +
                              r1 * r2 * m.vertices[t[2]];
    if (!impl_->box.contains(p)) continue;
    if (insideSolid(p + kProbe * impl_->unit_normals[std::min(tri, cdf.size() - 1)])) continue;
    samples.push_back(p);
  }
  return samples;
}

}  // namespace sim_world
