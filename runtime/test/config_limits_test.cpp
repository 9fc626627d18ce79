// The parameter table is the one validator (issue 13): whatever it accepts, the loop's
// constructors accept too. Five keys the table allowed and a constructor refused (exit 1
// instead of 2) were safety.reacquire_s, safety.reacquire_max_gap_s (>= 0 against > 0),
// safety.handle_force_release_n, control.latency_s ([0, inf) against [0, 1]) and
// fusion.standing_width_m; this test would have found each of them.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "canefollow/backends/serial_base.hpp"
#include "canefollow/backends/serial_port.hpp"
#include "canefollow/config/config_yaml.hpp"
#include "canefollow/runtime/following_loop.hpp"

namespace canefollow {
namespace {

BaseStatus still_base(double t_s) {
  BaseStatus s;
  s.valid = true;
  s.link_ok = true;
  s.t_received_s = t_s;
  return s;
}

/// Builds the loop and runs a few ticks without frames: nothing throws and every wheel
/// command is finite.
void expect_loop_runs(const Config& cfg, const std::string& what) {
  SCOPED_TRACE(what);
  try {
    FollowingLoop loop(cfg);
    const std::vector<CameraFrame> none;
    for (int k = 1; k <= 3; ++k) {
      const double t_s = k * cfg.dt_s();
      const TickRecord& r = loop.tick(t_s, none, still_base(t_s));
      for (const double w : r.wheel_command.w_radps) EXPECT_TRUE(std::isfinite(w));
    }
  } catch (const std::exception& e) {
    ADD_FAILURE() << "the table accepts it but the loop refuses it: " << e.what();
  }
}

// Every numeric key at the smallest and at the largest value the table allows (the other
// keys at their defaults, once for each method): validate() passes and the FollowingLoop is
// built and ticks.
TEST(ConfigLimits, TheLoopAcceptsEveryNumericKeyAtBothEndsOfItsRange) {
  for (const Method method : {Method::kImproved, Method::kPaper}) {
    Config base = default_config();
    base.method = method;
    const auto limits = numeric_key_limits(base);
    ASSERT_GT(limits.size(), 90u);
    for (const NumericKeyLimits& k : limits) {
      ASSERT_TRUE(std::isfinite(k.min) && std::isfinite(k.max)) << k.key;
      for (const double v : {k.min, k.max}) {
        Config c = base;
        k.set(c, v);
        const std::string what = k.key + " = " + std::to_string(v) +
                                 (method == Method::kPaper ? " (paper)" : " (improved)");
        ASSERT_NO_THROW(validate(c)) << what;
        expect_loop_runs(c, what);
      }
    }
  }
}

// The serial base's constructor checks the baud and safety.link_timeout_s itself: at the
// table's bounds it accepts them, and the table's baud list is the port's own.
TEST(ConfigLimits, TheSerialBaseAcceptsTheTablesBaudsAndLinkTimeouts) {
  const Config base = default_config();
  for (const NumericKeyLimits& k : numeric_key_limits(base)) {
    if (k.key != "base.serial.baud" && k.key != "safety.link_timeout_s") continue;
    for (const double v : {k.min, k.max}) {
      Config c = base;
      k.set(c, v);
      c.base.serial.port = "/nonexistent/canefollow-test-port";  // opened later, never here
      ASSERT_NO_THROW(validate(c));
      EXPECT_NO_THROW(SerialBase{c}) << k.key << " = " << v;
    }
  }
  for (const ConfigKeyInfo& info : config_keys()) {
    if (info.key == "base.serial.baud") {
      EXPECT_EQ(info.range, "one of: " + SerialPort::supported_bauds());
    }
  }
}

}  // namespace
}  // namespace canefollow
