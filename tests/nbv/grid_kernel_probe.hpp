#pragma once
#include <cstdint>
#include <vector>

#include "grid.hpp"

/// Hashes points on the GPU with the same NBV_HD code the CPU uses (test helper).
std::vector<std::uint32_t> hashOnDevice(const nbv::GridGeometry& grid,
                                        const std::vector<float>& xyz);
