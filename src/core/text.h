#pragma once
// Text helpers shared by every reader of waggle's files and options.

#include <string>
#include <string_view>

namespace waggle::core {

// `s` without its leading and trailing white space (space, tab, CR, LF).
std::string trim(std::string_view s);

}  // namespace waggle::core
