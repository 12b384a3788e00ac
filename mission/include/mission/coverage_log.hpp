#pragma once
#include <optional>
#include <vector>

namespace mission {

/// Coverage at one moment of mission time.
struct CoverageSample {
  double t = 0.0;        ///< mission time, s (battery swaps on the ground included)
  double surface = 0.0;  ///< share of ground-truth surface samples observed, [0, 1]
  double volume = 0.0;   ///< share of the box's ground-truth voxels the map knows, [0, 1]
  double flight_t = 0.0;  ///< flight time so far, s: mission time less the battery swaps
};

/// Coverage over mission time, in time order.
class CoverageLog {
 public:
  /// Appends a sample; throws std::invalid_argument when t goes back in time.
  void add(const CoverageSample& sample);

  /// First mission time at which surface coverage reached `fraction` (T50, T80, T95), linearly
  /// interpolated between samples; nothing when it never did. With `clock`
  /// &CoverageSample::flight_t: the flight time instead (battery swaps left out).
  std::optional<double> timeToSurface(double fraction, double CoverageSample::*clock = &CoverageSample::t) const;

  const std::vector<CoverageSample>& samples() const { return samples_; }
  CoverageSample last() const { return samples_.empty() ? CoverageSample{} : samples_.back(); }

 private:
  std::vector<CoverageSample> samples_;
};

}  // namespace mission
