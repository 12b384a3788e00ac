// libFuzzer target: mapping::loadCloud on one cloud format, chosen at build time by
// NBV_FUZZ_EXTENSION (".pcd", ".ply", ".xyz", ".las", ".laz"; .csv and .txt share .xyz's parser).
#include "fuzz_input.hpp"
#include "mapping/cloud_io.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  nbv_fuzz::quiet();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = nbv_fuzz::writeInput(data, size, NBV_FUZZ_EXTENSION);
  return nbv_fuzz::run([&] { mapping::loadCloud(path); });
}
