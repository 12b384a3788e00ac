#include <gtest/gtest.h>

#include <random>

#include "nbv/cuda_device.hpp"
#include "grid.hpp"
#ifdef NBV_TEST_CUDA
#include "grid_kernel_probe.hpp"
#endif

namespace {

TEST(CudaDevice, QueryNeverThrowsAndIsEmptyWithoutBackend) {
  const auto dev = nbv::queryCudaDevice();
  if (!nbv::cudaBackendBuilt()) {
    EXPECT_FALSE(dev.has_value());
  }
  if (dev) {
    EXPECT_FALSE(dev->name.empty());
    EXPECT_GT(dev->total_bytes, 0u);
  }
}

TEST(CudaDevice, GpuHashEqualsCpuHash) {
  if (!nbv::queryCudaDevice()) GTEST_SKIP() << "no CUDA device answers";
#ifdef NBV_TEST_CUDA
  const nbv::GridGeometry g{{-32.f, -32.f, 0.f}, {0.5f, 0.5f, 0.5f}, {128, 128, 64}};
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-40.f, 40.f);
  std::vector<float> xyz(3 * 100000);
  for (float& v : xyz) v = u(rng);
  const auto gpu = hashOnDevice(g, xyz);
  int outside = 0;
  for (std::size_t i = 0; i < gpu.size(); ++i) {
    const auto cpu = g.linearIndex(g.cellOf(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]));
    ASSERT_EQ(gpu[i], cpu) << "point " << i;
    outside += cpu == nbv::GridGeometry::kOutside;
  }
  EXPECT_GT(outside, 0);
  EXPECT_LT(outside, int(gpu.size()));
#endif
}

}  // namespace
