// libFuzzer target: the mission YAML (config::missionConfigSection().loadText), in memory.
#include <string_view>

#include "fuzz_input.hpp"
#include "config/mission_config.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  nbv_fuzz::quiet();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return nbv_fuzz::run([&] {
    config::MissionConfig config;
    config::missionConfigSection(config).loadText(
        std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.yaml");
  });
}
