#pragma once
// Argument checks of the design-time library: throw std::invalid_argument with the message when the
// condition does not hold (never used in control/'s per-step code, which throws nothing).
#include <fmt/format.h>

#include <stdexcept>
#include <string>

namespace amcgen {

inline void require(bool ok, const std::string& msg) {
  if (!ok) throw std::invalid_argument(msg);
}

/// "who: what (got value)".
inline void require(bool ok, const char* who, const char* what, double value) {
  if (!ok) throw std::invalid_argument(fmt::format("{}: {} (got {})", who, what, value));
}

}  // namespace amcgen
