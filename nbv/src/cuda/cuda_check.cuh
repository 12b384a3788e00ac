#pragma once
#include <cuda_runtime.h>

#include <stdexcept>
#include <string>

namespace nbv::cuda {

/// Every CUDA call is checked; a failure names the call and the runtime's message.
inline void check(cudaError_t status, const char* what) {
  if (status != cudaSuccess) {
    throw std::runtime_error(std::string("CUDA error in ") + what + ": " +
                             cudaGetErrorString(status));
  }
}

}  // namespace nbv::cuda

#define NBV_CUDA_CHECK(call) ::nbv::cuda::check((call), #call)
