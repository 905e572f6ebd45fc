// Prints the C++ network configurations and their official weight lists as JSON, so the Python
// tools' tests (tools/tests/test_config.py) check that tools/pvn3d_ref defines the same `full`,
// `tiny` and `compact` configurations and produces the same state_dict keys and shapes as host/.
// `--parse` reads one configuration (JSON) from stdin and prints NetworkConfig::from_json() of it
// back through to_json(): the Python configurations must load in C++ unchanged.
#include <cstring>
#include <exception>
#include <iostream>

#include <nlohmann/json.hpp>

#include "host/network_config.h"
#include "host/weights.h"

namespace {

nlohmann::json weights(const pvn3d::NetworkConfig& c) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& s : pvn3d::expected_weights(c))
    list.push_back({{"key", s.key}, {"shape", s.shape}, {"used", s.used}});
  return list;
}

}  // namespace

int main(int argc, char** argv) {
  using pvn3d::NetworkConfig;
  if (argc == 2 && std::strcmp(argv[1], "--parse") == 0) {
    try {
      std::cout << NetworkConfig::from_json(nlohmann::json::parse(std::cin)).to_json().dump()
                << "\n";
      return 0;
    } catch (const std::exception& e) {
      std::cerr << "pvn3d_config_dump: " << e.what() << "\n";
      return 1;
    }
  }
  nlohmann::json out;
  const std::pair<const char*, NetworkConfig> configs[] = {
      {"full", NetworkConfig::full()},       {"full_2", NetworkConfig::full(2)},
      {"tiny", NetworkConfig::tiny()},       {"tiny_2", NetworkConfig::tiny(2)},
      {"compact", NetworkConfig::compact()},
  };
  for (const auto& [name, c] : configs) {
    out["configs"][name] = c.to_json();
    out["weights"][name] = weights(c);
  }
  std::cout << out.dump() << "\n";
  return 0;
}
