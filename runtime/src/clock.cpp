#include "canefollow/runtime/clock.hpp"

#include <chrono>
#include <thread>

namespace canefollow {

namespace {
long long steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

SteadyClock::SteadyClock() : start_ns_(steady_ns()) {}

double SteadyClock::now_s() const {
  return static_cast<double>(steady_ns() - start_ns_) * 1e-9;
}

void SteadyClock::sleep_until(double t_s) {
  const auto target = std::chrono::steady_clock::time_point(
      std::chrono::nanoseconds(start_ns_ + static_cast<long long>(t_s * 1e9)));
  std::this_thread::sleep_until(target);
}

}  // namespace canefollow
