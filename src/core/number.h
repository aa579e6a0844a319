#pragma once
// One way to write a double as text, for every file and message waggle
// writes (CSV, JSON, channel specs, reports): the shortest %g form, of at
// least 6 significant digits, that reads back to the same double; integers
// below 1e15 as integers; "nan", "inf" and "-inf" for the rest.

#include <string>

namespace waggle::core {

std::string format_number(double v);

}  // namespace waggle::core
