#pragma once
// Configuration-time checks shared by the libraries' constructors (never on a tick path).
#include <cmath>
#include <stdexcept>
#include <string>

namespace canefollow {

/// Throws std::invalid_argument naming the field and the value unless it is finite and > 0.
inline void require_positive(const char* field, double value) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(std::string(field) + " = " + std::to_string(value) +
                                ": must be finite and > 0");
  }
}

}  // namespace canefollow
