#include <cuda_runtime.h>

#include <stdexcept>
#include <string>

#include "grid_kernel_probe.hpp"

namespace {
void check(cudaError_t e, const char* what) {
  if (e != cudaSuccess) throw std::runtime_error(std::string(what) + ": " + cudaGetErrorString(e));
}

__global__ void hashKernel(nbv::GridGeometry grid, const float* xyz, std::uint32_t* out, int n) {
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i < n) out[i] = grid.linearIndex(grid.cellOf(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]));
}
}  // namespace

std::vector<std::uint32_t> hashOnDevice(const nbv::GridGeometry& grid,
                                        const std::vector<float>& xyz) {
  const int n = static_cast<int>(xyz.size() / 3);
  float* d_xyz = nullptr;
  std::uint32_t* d_out = nullptr;
  check(cudaMalloc(&d_xyz, xyz.size() * sizeof(float)), "cudaMalloc");
  check(cudaMalloc(&d_out, n * sizeof(std::uint32_t)), "cudaMalloc");
  check(cudaMemcpy(d_xyz, xyz.data(), xyz.size() * sizeof(float), cudaMemcpyHostToDevice), "copy");
  hashKernel<<<(n + 255) / 256, 256>>>(grid, d_xyz, d_out, n);
  check(cudaGetLastError(), "hashKernel launch");
  std::vector<std::uint32_t> out(n);
  check(cudaMemcpy(out.data(), d_out, n * sizeof(std::uint32_t), cudaMemcpyDeviceToHost), "copy");
  cudaFree(d_xyz);
  cudaFree(d_out);
  return out;
}
