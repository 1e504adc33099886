// libFuzzer target: the scenario YAML loader (and with it the parameter loader every YAML input goes
// through) on any text. Invariants: no crash or sanitizer finding; malformed YAML and bad values come
// back as errors, never as exceptions out of parse_scenario.
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <string>

#include "skytrack/sim/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception&) {
    return 0;  // not YAML: load_scenario reports this as an error before parse_scenario
  }
  auto scenario = skytrack::sim::parse_scenario(root, "fuzz");
  if (scenario.ok()) (void)skytrack::sim::dump_scenario(*scenario);
  return 0;
}
