#include "mission/coverage_log.hpp"

#include <stdexcept>
#include <string>

namespace mission {

void CoverageLog::add(const CoverageSample& sample) {
  if (!samples_.empty() && sample.t < samples_.back().t) {
    throw std::invalid_argument("coverage sample at t=" + std::to_string(sample.t) +
                                " s is earlier than the last one at t=" +
                                std::to_string(samples_.back().t) + " s");
  }
  samples_.push_back(sample);
}

std::optional<double> CoverageLog::timeToSurface(double fraction, double CoverageSample::*clock) const {
  for (std::size_t i = 0; i < samples_.size(); ++i) {
    const CoverageSample& s = samples_[i];
    if (s.surface < fraction) continue;
    if (i == 0) return s.*clock;
    const CoverageSample& p = samples_[i - 1];
    const double span = s.surface - p.surface;
    return span > 0.0 ? p.*clock + (fraction - p.surface) / span * (s.*clock - p.*clock) : s.*clock;
  }
  return std::nullopt;
}

}  // namespace mission
