// `nbv bench`: per-step timings of the particle simulation by stage, on synthetic collider
// clouds (a terrain with holes, stacked as floors where more points are asked for than one
// surface holds), with the device-to-device copy bandwidth of the same run as the baseline.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "file_formats/atomic_file.hpp"
#include "report/report.hpp"
#include "nbv/cuda_device.hpp"
#include "nbv/generator.hpp"
#include "physics.hpp"  // the synthetic cloud draws its holes with the simulation's own generator

namespace nbv_cli {

namespace {
struct BenchOptions {
  std::string backend = "auto";
  std::vector<int> particles{16384};
  std::vector<int> colliders{65536};
  int steps = 100;
  std::string cell_order = "linear";
  bool to_nbv = false;
  int to_nbv_seeds = 1;
  bool breakdown = false;
  bool half = false;
  bool whole_fall = false;
  std::uint32_t cell_lists = nbv::SimulationParams{}.cell_list_max_particles;
  std::vector<std::uint32_t> lanes{nbv::SimulationParams{}.lanes_per_particle};
  float box = 64.f;
  std::string json;
};

/// Exactly `count` points, deterministic for a seed: a rolling terrain (spacing just over d,
/// so downsampling keeps it) with 24 round holes of 0.5-3 m radius; points beyond what the
/// terrain holds go to vertical walls (facades, which do not stop falling particles) with
/// windows, spread evenly across x.
std::vector<Eigen::Vector3f> terrainCloud(const nbv::Box& box, std::size_t count, float spacing,
                                          std::uint32_t seed) {
  const Eigen::Vector3f ext = box.max - box.min;
  const auto nx = static_cast<std::size_t>(ext.x() / spacing), ny = static_cast<std::size_t>(ext.y() / spacing);
  const auto nz = static_cast<std::size_t>(0.7f * ext.z() / spacing);
  nbv::StepConstants rng{};
  rng.seed_lo = seed;
  const auto terrain = [&](float x, float y) {
    return box.min.z() + 0.2f * ext.z() + 1.5f * std::sin(0.21f * x) * std::cos(0.17f * y);
  };
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(count);
  std::vector<Eigen::Vector3f> holes;  // (x, y, radius)
  for (std::uint32_t h = 0; h < 24; ++h) {
    holes.emplace_back(box.min.x() + ext.x() * nbv::uniform01(rng, 0, h, 0),
                       box.min.y() + ext.y() * nbv::uniform01(rng, 0, h, 1), 0.5f + 2.5f * nbv::uniform01(rng, 0, h, 2));
  }
  for (std::size_t j = 0; j < ny && pts.size() < count; ++j) {
    for (std::size_t i = 0; i < nx && pts.size() < count; ++i) {
      const float x = box.min.x() + (float(i) + 0.5f) * spacing, y = box.min.y() + (float(j) + 0.5f) * spacing;
      bool hole = false;
      for (const auto& h : holes) hole |= (Eigen::Vector2f(x, y) - h.head<2>()).norm() < h.z();
      if (!hole) pts.emplace_back(x, y, terrain(x, y));
    }
  }
  // Walls with windows hold fewer points than ny * nz: add walls until the count is met.
  const std::vector<Eigen::Vector3f> ground = pts;
  const std::size_t per_wall = ny * nz;
  for (std::size_t walls = (count - std::min(count, pts.size()) + per_wall - 1) / per_wall; pts.size() < count; ++walls) {
    pts = ground;
    for (std::size_t w = 0; w < walls && pts.size() < count; ++w) {
      const float x = box.min.x() + ext.x() * (float(w) + 0.5f) / float(walls) + 0.01f;
      for (std::size_t k = 0; k < nz && pts.size() < count; ++k) {
        for (std::size_t j = 0; j < ny && pts.size() < count; ++j) {
          const float y = box.min.y() + (float(j) + 0.5f) * spacing;
          const float z = terrain(x, y) + 1.f + float(k) * spacing;
          const bool window = (j / 8) % 3 == 1 && (k / 6) % 2 == 1;
          if (!window && z < box.max.z() - 1.f) pts.emplace_back(x, y, z);
        }
      }
    }
    if (ext.x() / float(walls + 1) < spacing) break;  // no room for another wall
  }
  return pts;
}

/// Device-memory bytes one step must move at least (each table read and written once;
/// 3 onesweep passes over 32-bit keys and values for the sort), per particle.
double minimalBytesPerParticleStep() {
  const double state = 3 * 16.0;                      // pos, vel, col: a 16-byte float4 each
  const double clear = 4;                             // sorted key
  const double sort = 3 * 2 * 8 + 8;                  // 3 passes of read+write key+value, one histogram read
  const double reorder = 8 + 2 * state + 8;           // key+value, gather state, write state, cell ranges
  const double step = state + state + 8;              // read sorted state, write new state, next key+value
  return clear + sort + reorder + step;
}

double msSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

/// Where the time of a run() of `steps` steps went: the same steps from the same fresh start
/// without convergence checks, and one read-back of the gain grid as a check makes it.
nlohmann::json runBreakdown(const BenchOptions& opt, const nbv::SimulationParams& p, const nbv::Box& box,
                            const std::vector<Eigen::Vector3f>& cloud, int steps) {
  auto again = nbv::NbvGenerator::create(parseBackend(opt.backend), p, box);
  again->addColliders(cloud);
  double per_step = 0;
  for (const auto& [name, ms] : again->runSteps(steps)) {
    if (name == "total") per_step = ms;
  }
  const auto start = std::chrono::steady_clock::now();
  const std::size_t cells = again->gainCells().size();
  return {{"steps_only_ms", per_step * steps}, {"read_gain_ms", msSince(start)}, {"gain_cells", cells}};
}

/// Time to NBVs from a fresh start (the paper's "< 3 s"), for particle seeds 1..to_nbv_seeds:
/// "to_nbv" is seed 1's run with its gaps (to compare variants), "to_nbv_median" the median
/// over seeds (the convergence rule's step count varies with the draw). "setup_ms" is the
/// collider upload before run() (hash, graphs), which the time to NBVs does not include.
nlohmann::json timeToNbvs(const BenchOptions& opt, nbv::SimulationParams p, const nbv::Box& box,
                          std::size_t colliders) {
  nlohmann::json out, seeds = nlohmann::json::array();
  std::vector<double> ms, steps;
  const std::vector<Eigen::Vector3f> cloud = terrainCloud(box, colliders, 1.02f * nbv::colliderMinDistance(p), 7);
  for (int seed = 1; seed <= opt.to_nbv_seeds; ++seed) {
    p.seed = static_cast<std::uint64_t>(seed);
    auto fresh = nbv::NbvGenerator::create(parseBackend(opt.backend), p, box);
    const auto setup = std::chrono::steady_clock::now();
    fresh->addColliders(cloud);
    const double setup_ms = msSince(setup);
    const nbv::NbvResult r = fresh->run(Eigen::Vector3f(opt.box / 2, opt.box / 2, opt.box * 0.9f));
    nlohmann::json one = {{"seed", seed}, {"ms", r.compute_ms}, {"steps", r.steps}, {"converged", r.converged},
                          {"viewpoints", r.viewpoints.size()}, {"gain_events", r.gain_events},
                          {"cell_list_overflows", r.cell_list_overflows}, {"setup_ms", setup_ms}};
    if (opt.breakdown) one.update(runBreakdown(opt, p, box, cloud, r.steps));
    if (seed == 1) {
      out["to_nbv"] = one;
      for (const nbv::Viewpoint& v : r.viewpoints) {
        out["to_nbv"]["gaps"].push_back({v.gap.x(), v.gap.y(), v.gap.z(), v.normalized_gain});
      }
    }
    seeds.push_back(one);
    ms.push_back(r.compute_ms);
    steps.push_back(r.steps);
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  out["to_nbv_seeds"] = seeds;
  out["to_nbv_median"] = {{"ms", median(ms)}, {"steps", median(steps)}};
  return out;
}

/// One run of the sweep: ms per step by stage, memory, and with --to-nbv the time to NBVs.
nlohmann::json benchRun(const BenchOptions& opt, const nbv::Box& box, int particles, int colliders,
                        std::uint32_t lanes, std::string& backend) {
  nbv::SimulationParams p;
  p.particle_count = static_cast<std::uint32_t>(particles);
  p.lanes_per_particle = lanes;
  p.cell_order = opt.cell_order == "morton" ? nbv::CellOrder::Morton : nbv::CellOrder::Linear;
  p.half_precision_colliders = opt.half;
  p.skip_free_fall = !opt.whole_fall;
  p.cell_list_max_particles = opt.cell_lists;
  auto gen = nbv::NbvGenerator::create(parseBackend(opt.backend), p, box);
  gen->addColliders(terrainCloud(box, std::size_t(colliders), 1.02f * nbv::colliderMinDistance(p), 7));
  backend = gen->backendName();
  nlohmann::json run;
  run["particles"] = particles;
  run["colliders"] = gen->colliderCount();
  run["lanes_per_particle"] = gen->lanesPerParticle();
  nlohmann::json st;
  double total = 0;
  for (const auto& [name, ms] : gen->runSteps(opt.steps)) {
    if (name == "total") total = ms;
    else st[name] = ms;
  }
  run["ms_per_step"] = total;
  run["stages_ms"] = st;
  run["bytes"] = gen->deviceBytes();
  run["particle_steps_per_s"] = particles / (total * 1e-3);
  run["min_traffic_gbps"] = minimalBytesPerParticleStep() * particles / (total * 1e-3) / 1e9;
  if (opt.to_nbv) run.update(timeToNbvs(opt, p, box, std::size_t(colliders)));
  spdlog::info("{} particles, {} colliders, {} lanes: {:.4f} ms/step", particles, gen->colliderCount(),
               gen->lanesPerParticle(), total);
  return run;
}

int runBench(const BenchOptions& opt) {
  nlohmann::json out;
  const auto dev = nbv::queryCudaDevice();
  out["device"] = dev ? dev->name : "cpu only";
  if (const auto bw = nbv::measureDeviceCopyBandwidth()) out["d2d_copy_gbps"] = *bw;
  out["box_m"] = opt.box;
  out["steps"] = opt.steps;
  out["cell_order"] = opt.cell_order;
  out["half_precision_colliders"] = opt.half;
  out["skip_free_fall"] = !opt.whole_fall;
  out["cell_list_max_particles"] = opt.cell_lists;
  out["runs"] = nlohmann::json::array();
  const nbv::Box box{Eigen::Vector3f::Zero(), Eigen::Vector3f::Constant(opt.box)};
  std::string backend;
  for (const int particles : opt.particles) {
    for (const int colliders : opt.colliders) {
      for (const std::uint32_t lanes : opt.lanes) out["runs"].push_back(benchRun(opt, box, particles, colliders, lanes, backend));
    }
  }
  out["backend"] = backend;
  const std::string text = out.dump(2);
  if (opt.json.empty()) {
    std::puts(text.c_str());
    return 0;
  }
  file_formats::writeFileAtomically(opt.json, text + "\n");
  // The paper's Fig. 8 of this run, beside the JSON.
  report::ReportData report;
  report.title = "nbv bench · " + out["backend"].get<std::string>() + " · " +
                 out["device"].get<std::string>();
  report.run = {{"device", out["device"]}, {"backend", out["backend"]}, {"steps", opt.steps}};
  report.bench = nlohmann::json::array({out});
  std::filesystem::path dir = std::filesystem::path(opt.json).parent_path();
  if (dir.empty()) dir = ".";
  const std::filesystem::path page = report::writeReport(dir, report);
  spdlog::info("bench: {} and {}", opt.json, page.string());
  return 0;
}
}  // namespace

Command addBench(CLI::App& app) {
  auto opt = std::make_shared<BenchOptions>();
  app.add_option("--backend", opt->backend)->check(CLI::IsMember({"auto", "cpu", "cuda"}));
  app.add_option("--particles", opt->particles, "particle counts")->delimiter(',')->check(CLI::Range(1, 1 << 24));
  app.add_option("--colliders", opt->colliders, "collider counts")->delimiter(',')->check(CLI::Range(0, std::numeric_limits<int>::max()));
  app.add_option("--steps", opt->steps, "steps per run")->check(CLI::Range(1, std::numeric_limits<int>::max()));
  app.add_option("--cell-order", opt->cell_order)->check(CLI::IsMember({"linear", "morton"}));
  app.add_option("--box", opt->box, "edge of the cubic box b, m")->check(CLI::PositiveNumber);
  app.add_flag("--half", opt->half, "store collider positions in binary16");
  app.add_option("--cell-lists", opt->cell_lists,
                 "GPU cell lists up to this many particles, a sort above; 0 = always sort");
  app.add_option("--lanes", opt->lanes, "GPU lanes per particle on cell lists (0 = automatic)")
      ->delimiter(',')
      ->check(CLI::IsMember({0, 1, 2, 4, 8, 16, 32}));
  app.add_flag("--whole-fall", opt->whole_fall, "simulate the paper's whole fall from b's top to its floor");
  app.add_flag("--to-nbv", opt->to_nbv, "also time a whole run() to NBVs from a fresh start");
  app.add_option("--to-nbv-seeds", opt->to_nbv_seeds, "time --to-nbv for particle seeds 1..N, with the median")
      ->check(CLI::Range(1, 1000));
  app.add_flag("--breakdown", opt->breakdown,
               "with --to-nbv: time the same steps without checks, and one gain read-back, per seed");
  app.add_option("--json", opt->json, "write the results to this file, and the Fig. 8 page report.html beside it");
  return [opt] { return runBench(*opt); };
}

}  // namespace nbv_cli
