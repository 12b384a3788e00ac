// The synthetic survey block of issue 34, written for `nbv plan` (never committed: 1.2 GB):
// a square ground of `side` m with round holes of 1-3 m radius and box buildings, sampled as
// an airborne scanner would see it (ground, roofs and walls, 1 cm of noise) at `per_m2`
// points per m^2, as a binary .pcd; the holes' centres and radii go to a JSON file beside it.
//   make_survey_block OUT.pcd [side_m=512] [per_m2=390] [holes=40] [buildings=30] [seed=1]
// 512 m at 390 per m^2 is 1.03e8 points.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

struct Hole {
  double x, y, r;
};
struct Building {
  double x0, y0, x1, y1, h;
};

class PcdWriter {
 public:
  explicit PcdWriter(const std::string& path) : out_(path, std::ios::binary) {
    if (!out_) throw std::runtime_error(path + ": cannot be written");
    out_ << header(0);  // rewritten with the count at the end (same length: fixed-width counts)
  }
  void add(double x, double y, double z) {
    const float p[3] = {float(x), float(y), float(z)};
    buffer_.insert(buffer_.end(), p, p + 3);
    ++count_;
    if (buffer_.size() >= (1u << 22)) flush();
  }
  std::size_t finish() {
    flush();
    out_.seekp(0);
    out_ << header(count_);
    return count_;
  }

 private:
  static std::string header(std::size_t n) {
    char count[32];
    std::snprintf(count, sizeof count, "%012zu", n);
    return std::string("# .PCD v0.7 - the synthetic survey block of issue 34\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n"
                       "TYPE F F F\nCOUNT 1 1 1\nWIDTH ") + count + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
           count + "\nDATA binary\n";
  }
  void flush() {
    out_.write(reinterpret_cast<const char*>(buffer_.data()), std::streamsize(buffer_.size() * sizeof(float)));
    buffer_.clear();
  }
  std::ofstream out_;
  std::vector<float> buffer_;
  std::size_t count_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"the synthetic survey block of issue 34, a binary .pcd and OUT.pcd.holes.json"};
  std::string path;
  double side = 512.0, per_m2 = 390.0;
  int hole_count = 40, building_count = 30;
  unsigned seed = 1;
  app.add_option("out", path, "the .pcd to write")->required();
  // The buildings stand 30 m in from the edge and are up to 30 m wide.
  app.add_option("side_m", side, "edge of the square ground, m")->check(CLI::Range(100.0, 1.0e5));
  app.add_option("per_m2", per_m2, "points per m^2")->check(CLI::PositiveNumber);
  app.add_option("holes", hole_count, "round holes of 1-3 m radius")->check(CLI::NonNegativeNumber);
  app.add_option("buildings", building_count, "box buildings 5-25 m high")->check(CLI::NonNegativeNumber);
  app.add_option("seed", seed, "random seed");
  CLI11_PARSE(app, argc, argv);
  std::mt19937 rng(seed);
  const auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  std::normal_distribution<double> noise(0.0, 0.01);
  const double half = side / 2, step = 1.0 / std::sqrt(per_m2);

  // Buildings first, then holes 20 m or more from each other and 8 m from every building and
  // from the box's edge (home lies in the minimum corner).
  // Rejection sampling, bounded: too many for the side is said, not looped on.
  constexpr int kTries = 100000;
  const auto giveUp = [&](const char* what, std::size_t placed, int wanted) {
    std::fprintf(stderr, "make_survey_block: cannot place %d %s apart on a %.0f m side (placed %zu); ask for fewer or a larger side_m\n",
                 wanted, what, side, placed);
    std::exit(2);
  };
  std::vector<Building> buildings;
  for (int tries = 0; int(buildings.size()) < building_count; ++tries) {
    if (tries == kTries) giveUp("buildings", buildings.size(), building_count);
    const double w = uniform(10, 30), d = uniform(10, 30), x = uniform(-half + 30, half - 30 - w), y = uniform(-half + 30, half - 30 - d);
    const Building b{x, y, x + w, y + d, uniform(5, 25)};
    bool apart = true;
    for (const Building& o : buildings) apart = apart && (b.x1 + 10 < o.x0 || o.x1 + 10 < b.x0 || b.y1 + 10 < o.y0 || o.y1 + 10 < b.y0);
    if (apart) buildings.push_back(b);
  }
  const auto inBuilding = [&](double x, double y, double margin) {
    for (const Building& b : buildings)
      if (x > b.x0 - margin && x < b.x1 + margin && y > b.y0 - margin && y < b.y1 + margin) return true;
    return false;
  };
  std::vector<Hole> holes;
  for (int tries = 0; int(holes.size()) < hole_count; ++tries) {
    if (tries == kTries) giveUp("holes", holes.size(), hole_count);
    const Hole h{uniform(-half + 20, half - 20), uniform(-half + 20, half - 20), uniform(1.0, 3.0)};
    bool apart = !inBuilding(h.x, h.y, 8.0 + h.r);
    for (const Hole& o : holes) apart = apart && std::hypot(h.x - o.x, h.y - o.y) > 20.0;
    if (apart) holes.push_back(h);
  }
  const auto inHole = [&](double x, double y) {
    for (const Hole& h : holes)
      if (std::hypot(x - h.x, y - h.y) < h.r) return true;
    return false;
  };

  PcdWriter pcd(path);
  const auto jitter = [&] { return uniform(-0.3, 0.3) * step; };
  for (double y = -half + step / 2; y < half; y += step) {
    for (double x = -half + step / 2; x < half; x += step) {
      const double px = x + jitter(), py = y + jitter();
      if (inHole(px, py) || inBuilding(px, py, 0.0)) continue;
      pcd.add(px, py, noise(rng));
    }
  }
  for (const Building& b : buildings) {
    for (double y = b.y0 + step / 2; y < b.y1; y += step)
      for (double x = b.x0 + step / 2; x < b.x1; x += step) pcd.add(x + jitter(), y + jitter(), b.h + noise(rng));
    // Walls, as far as a scanner passing overhead sees them (the same density).
    for (double z = step / 2; z < b.h; z += step) {
      for (double x = b.x0; x < b.x1; x += step) {
        pcd.add(x, b.y0 + noise(rng), z);
        pcd.add(x, b.y1 + noise(rng), z);
      }
      for (double y = b.y0; y < b.y1; y += step) {
        pcd.add(b.x0 + noise(rng), y, z);
        pcd.add(b.x1 + noise(rng), y, z);
      }
    }
  }
  const std::size_t n = pcd.finish();
  std::ofstream truth(path + ".holes.json");
  truth << "{\"points\": " << n << ", \"side_m\": " << side << ", \"holes\": [";
  for (std::size_t k = 0; k < holes.size(); ++k)
    truth << (k ? ", " : "") << "{\"x\": " << holes[k].x << ", \"y\": " << holes[k].y << ", \"r\": " << holes[k].r << "}";
  truth << "], \"buildings\": [";
  for (std::size_t k = 0; k < buildings.size(); ++k) {
    const Building& b = buildings[k];
    truth << (k ? ", " : "") << "[" << b.x0 << ", " << b.y0 << ", " << b.x1 << ", " << b.y1 << ", " << b.h << "]";
  }
  truth << "]}\n";
  std::printf("%s: %zu points, %zu holes, %zu buildings\n", path.c_str(), n, holes.size(), buildings.size());
  return 0;
}
