#pragma once
// The injected clock of the following loop: simulated time in the simulator (sleeping
// advances the world), the steady clock on the robot.

namespace canefollow {

class Clock {
 public:
  virtual ~Clock() = default;
  /// Seconds since the clock's start.
  virtual double now_s() const = 0;
  /// Returns at (or, on a real clock, just after) `t_s`.
  virtual void sleep_until(double t_s) = 0;
};

/// std::chrono::steady_clock, zero at construction.
class SteadyClock final : public Clock {
 public:
  SteadyClock();
  double now_s() const override;
  void sleep_until(double t_s) override;

 private:
  long long start_ns_;
};

}  // namespace canefollow
