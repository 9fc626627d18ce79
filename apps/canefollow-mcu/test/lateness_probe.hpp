#pragma once
// How well this machine keeps real time while a real-time test runs: a thread that sleeps 1 ms
// at a time and records how late it wakes (on an idle machine a few tenths of a millisecond;
// beside busy processes on few cores, tens of milliseconds). A test that measures timing
// across processes (the watchdog's trip, a trial paced in real time) runs one beside its
// measurement and skips, saying so, when the machine was too late to measure; and reads
// canefollow-mcu's own report of its late wakes (late_ms_reported).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>

namespace canefollow::test {

struct Lateness {
  double max_ms = 0.0;  // the latest wake
  long over_5ms = 0;    // wakes later than 5 ms
  long wakes = 0;
};

class LatenessProbe {
 public:
  LatenessProbe() : thread_([this] { run(); }) {}
  ~LatenessProbe() { stop(); }
  LatenessProbe(const LatenessProbe&) = delete;
  LatenessProbe& operator=(const LatenessProbe&) = delete;

  /// Stops the probe (once) and returns what it measured.
  Lateness stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    return result_;
  }

 private:
  void run() {
    using Clock = std::chrono::steady_clock;
    constexpr auto kPeriod = std::chrono::milliseconds(1);
    while (!stop_) {
      const auto due = Clock::now() + kPeriod;
      std::this_thread::sleep_until(due);
      const double late_ms = std::chrono::duration<double, std::milli>(Clock::now() - due).count();
      result_.max_ms = std::max(result_.max_ms, late_ms);
      result_.over_5ms += late_ms > 5.0 ? 1 : 0;
      ++result_.wakes;
    }
  }

  std::atomic<bool> stop_{false};
  Lateness result_;  // written by the thread only, read after join
  std::thread thread_;
};

/// canefollow-mcu's own report on its standard error at exit ("woke late by up to X ms"), or
/// -1 when the text has none.
inline double late_ms_reported(const std::string& mcu_stderr) {
  const std::string key = "woke late by up to ";
  const std::size_t at = mcu_stderr.rfind(key);
  if (at == std::string::npos) return -1.0;
  return std::strtod(mcu_stderr.c_str() + at + key.size(), nullptr);
}

}  // namespace canefollow::test
