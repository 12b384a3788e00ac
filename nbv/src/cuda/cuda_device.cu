#include "cuda_check.cuh"
#include "nbv/cuda_device.hpp"

namespace nbv {

bool cudaBackendBuilt() { return true; }

std::optional<CudaDeviceInfo> queryCudaDevice() {
  int count = 0;
  if (cudaGetDeviceCount(&count) != cudaSuccess || count == 0) {
    cudaGetLastError();  // clear the sticky "no device" error
    return std::nullopt;
  }
  cudaDeviceProp prop{};
  NBV_CUDA_CHECK(cudaGetDeviceProperties(&prop, 0));
  CudaDeviceInfo info;
  info.name = prop.name;
  info.compute_major = prop.major;
  info.compute_minor = prop.minor;
  NBV_CUDA_CHECK(cudaMemGetInfo(&info.free_bytes, &info.total_bytes));
  return info;
}

}  // namespace nbv
