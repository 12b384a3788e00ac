#pragma once
#include <cmath>
#include <stdexcept>
#include <string>

namespace sim_world {

/// Throws std::invalid_argument "<owner>: <field> must be positive, got <v>" unless `v` is
/// finite and above zero: the check every sim_world parameter struct makes of its lengths,
/// rates and densities.
inline void requirePositive(double v, const char* owner, const char* field) {
  if (!(v > 0.0) || !std::isfinite(v))
    throw std::invalid_argument(std::string(owner) + ": " + field + " must be positive, got " + std::to_string(v));
}

}  // namespace sim_world
