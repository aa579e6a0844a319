#pragma once
// ParamError: what a module's validate() returns for a settings struct with a
// field out of range: the field as the scenario names it within the module's
// section ("width" for [arena] width) and why. The scenario prefixes the
// section and reports the file and line; the module's constructors only
// assert what validate() checks.

#include <cmath>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>

namespace waggle::core {

struct ParamError {
  std::string field;
  std::string message;
};
using ParamCheck = std::optional<ParamError>;

// A value as messages quote it.
template <class T>
std::string param_text(T v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

inline ParamCheck param_error(std::string_view field, std::string message) {
  return ParamError{std::string(field), std::move(message)};
}
inline ParamCheck check_positive(std::string_view field, double v) {
  if (!(v > 0.0) || !std::isfinite(v)) return param_error(field, "must be a positive number, got " + param_text(v));
  return std::nullopt;
}
inline ParamCheck check_non_negative(std::string_view field, double v) {
  if (!(v >= 0.0) || !std::isfinite(v)) return param_error(field, "must be >= 0, got " + param_text(v));
  return std::nullopt;
}
inline ParamCheck check_at_most(std::string_view field, double v, double max, std::string_view unit = "") {
  if (v > max) return param_error(field, "must be at most " + param_text(max) + std::string(unit));
  return std::nullopt;
}
inline ParamCheck check_probability(std::string_view field, double v) {
  if (!(v >= 0.0 && v <= 1.0)) return param_error(field, "must be a probability in [0, 1], got " + param_text(v));
  return std::nullopt;
}

}  // namespace waggle::core
