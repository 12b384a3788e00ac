// Built when the CUDA backend is not: no device can answer.
#include "nbv/cuda_device.hpp"

namespace nbv {
bool cudaBackendBuilt() { return false; }
std::optional<CudaDeviceInfo> queryCudaDevice() { return std::nullopt; }
std::optional<double> measureDeviceCopyBandwidth(std::size_t) { return std::nullopt; }
}  // namespace nbv
