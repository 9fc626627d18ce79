#pragma once
// The rules of the parameter table: what a key allows (text for the docs, the check, the
// numeric bounds). The generic ones are here; a rule between keys of one section lives
// with that section's rows (config_params_*.cpp).
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "config_codec.hpp"

namespace canefollow::config_detail {

/// The smallest and largest value a numeric rule allows, open ends given as the nearest
/// allowed double (numeric_key_limits()).
struct Bounds {
  double lo = 0.0;
  double hi = 0.0;
};
using MaybeBounds = std::optional<Bounds>;

/// A rule without numeric bounds (strings, enums, id lists).
struct NoBounds {
  template <class Owner>
  MaybeBounds operator()(const Owner&) const {
    return std::nullopt;
  }
};

/// Fixed bounds [lo, hi], whatever the other keys.
inline auto fixed_bounds(double lo, double hi) {
  return [lo, hi](const auto&) -> MaybeBounds { return Bounds{lo, hi}; };
}

/// The nearest double above / below `v` (an open end of a range).
inline double above(double v) {
  return std::nextafter(v, std::numeric_limits<double>::infinity());
}
inline double below(double v) {
  return std::nextafter(v, -std::numeric_limits<double>::infinity());
}

/// What a parameter allows: `text` for the docs, `fails(owner, value)` says why a value is
/// not allowed (or nothing), `bounds(owner)` the numeric range it allows. The owner is given
/// for rules between keys.
template <class F, class B = NoBounds>
struct Rule {
  std::string text;
  F fails;
  B bounds{};
};
template <class F>
Rule(const char*, F) -> Rule<F>;
template <class F>
Rule(std::string, F) -> Rule<F>;
template <class F, class B>
Rule(const char*, F, B) -> Rule<F, B>;
template <class F, class B>
Rule(std::string, F, B) -> Rule<F, B>;

/// "[lo, hi]", "(lo, hi]", ...: built by appending (GCC 12 reports a false -Wrestrict on
/// `"(" + std::string` once inlined here).
inline std::string interval(char open, double lo, double hi, char close) {
  std::string s(1, open);
  s += num_text(lo);
  s += ", ";
  s += num_text(hi);
  s += close;
  return s;
}

inline auto any_value() {
  return Rule{"any", [](const auto&, const auto&) -> Why { return std::nullopt; }};
}
inline auto in_range(double lo, double hi) {
  const std::string text = interval('[', lo, hi, ']');
  return Rule{text,
              [lo, hi, text](const auto&, const auto& v) -> Why {
                if (v >= lo && v <= hi) return std::nullopt;
                return "must be in " + text;
              },
              fixed_bounds(lo, hi)};
}
inline auto above_up_to(double lo, double hi) {
  const std::string text = interval('(', lo, hi, ']');
  return Rule{text,
              [lo, hi, text](const auto&, const auto& v) -> Why {
                if (v > lo && v <= hi) return std::nullopt;
                return "must be in " + text;
              },
              fixed_bounds(above(lo), hi)};
}
inline auto from_below(double lo, double hi) {
  const std::string text = interval('[', lo, hi, ')');
  return Rule{text,
              [lo, hi, text](const auto&, const auto& v) -> Why {
                if (v >= lo && v < hi) return std::nullopt;
                return "must be in " + text;
              },
              fixed_bounds(lo, below(hi))};
}
/// Every element of a list of numbers (Vec3, distortion) in [lo, hi].
inline auto each_in(double lo, double hi) {
  const std::string text = "each in " + interval('[', lo, hi, ']');
  return Rule{text,
              [lo, hi, text](const auto&, const auto& v) -> Why {
                for (double x : v) {  // Eigen 3.4 vectors iterate like std::array
                  if (!(x >= lo && x <= hi)) return "must have " + text;
                }
                return std::nullopt;
              },
              fixed_bounds(lo, hi)};
}
inline auto non_empty() {
  return Rule{"not empty", [](const auto&, const std::string& v) -> Why {
                if (!v.empty()) return std::nullopt;
                return "must not be empty";
              }};
}
/// A [min, max] range with min <= max, both in [lo, hi].
inline auto ordered_within(double lo, double hi) {
  const std::string text = "min <= max, each in " + interval('[', lo, hi, ']');
  return Rule{text,
              [lo, hi](const auto&, const RangeConfig& r) -> Why {
                if (!(r.min >= lo && r.min <= hi && r.max >= lo && r.max <= hi)) {
                  return "must have min and max in " + interval('[', lo, hi, ']');
                }
                if (r.min <= r.max) return std::nullopt;
                return "must have min <= max";
              },
              fixed_bounds(lo, hi)};
}
/// A frequency of a discrete filter run at rate_hz: at least `lo` and below the Nyquist

}  // namespace canefollow::config_detail
