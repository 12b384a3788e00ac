// libFuzzer target: sim_world::World::fromFile on one world-file format, chosen at build
// time by NBV_FUZZ_EXTENSION (".stl" ascii or binary, ".obj", ".ply" mesh or cloud, ".pcd").
#include "fuzz_input.hpp"
#include "sim_world/world.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  nbv_fuzz::quiet();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = nbv_fuzz::writeInput(data, size, NBV_FUZZ_EXTENSION);
  return nbv_fuzz::run([&] { sim_world::World::fromFile(path); });
}
