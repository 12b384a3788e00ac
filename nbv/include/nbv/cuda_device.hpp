#pragma once
#include <cstddef>
#include <optional>
#include <string>

namespace nbv {

/// What the CUDA runtime reports about the first device.
struct CudaDeviceInfo {
  std::string name;
  int compute_major = 0;
  int compute_minor = 0;
  std::size_t total_bytes = 0;
  std::size_t free_bytes = 0;
};

/// True when this build contains the CUDA backend (NBV_CUDA found nvcc).
bool cudaBackendBuilt();

/// The first CUDA device, or nothing when the backend is not built or no device answers.
std::optional<CudaDeviceInfo> queryCudaDevice();

/// Device-to-device copy bandwidth of the first device, GB/s counting bytes read plus bytes
/// written (the baseline for the simulation's memory traffic); nothing without a device.
std::optional<double> measureDeviceCopyBandwidth(std::size_t bytes = std::size_t(1) << 28);

}  // namespace nbv
