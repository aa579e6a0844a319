#pragma once
// Internal to the scenario layer (scenario_keys.cc, reading.cc): what the key
// table knows that a reading's conditional sections need.

#include <string>

namespace waggle::scenario {

// A controller name checked against the controller registry (throws
// std::invalid_argument naming the known controllers).
std::string parse_controller_name(const std::string& text);

}  // namespace waggle::scenario
