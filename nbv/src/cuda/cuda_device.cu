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

std::optional<double> measureDeviceCopyBandwidth(std::size_t bytes) {
  if (!queryCudaDevice()) return std::nullopt;
  void* a = nullptr;
  void* b = nullptr;
  NBV_CUDA_CHECK(cudaMalloc(&a, bytes));
  NBV_CUDA_CHECK(cudaMalloc(&b, bytes));
  NBV_CUDA_CHECK(cudaMemset(a, 1, bytes));
  cudaEvent_t start, stop;
  NBV_CUDA_CHECK(cudaEventCreate(&start));
  NBV_CUDA_CHECK(cudaEventCreate(&stop));
  NBV_CUDA_CHECK(cudaMemcpy(b, a, bytes, cudaMemcpyDeviceToDevice));  // warm-up
  constexpr int kRepeats = 20;
  NBV_CUDA_CHECK(cudaEventRecord(start));
  for (int i = 0; i < kRepeats; ++i) {
    NBV_CUDA_CHECK(cudaMemcpyAsync(i % 2 ? a : b, i % 2 ? b : a, bytes, cudaMemcpyDeviceToDevice));
  }
  NBV_CUDA_CHECK(cudaEventRecord(stop));
  NBV_CUDA_CHECK(cudaEventSynchronize(stop));
  float ms = 0;
  NBV_CUDA_CHECK(cudaEventElapsedTime(&ms, start, stop));
  cudaEventDestroy(start);
  cudaEventDestroy(stop);
  cudaFree(a);
  cudaFree(b);
  return 2.0 * double(bytes) * kRepeats / (ms * 1e-3) / 1e9;
}

}  // namespace nbv
