// The base half of the seam builds without OpenCV: this test links only canefollow::seam_base,
// whose include path has no OpenCV headers (they are under /usr/include/opencv4), so an
// include of the camera half here would not compile.
#include <gtest/gtest.h>

#include "canefollow/backends/base_backend.hpp"

namespace canefollow {
namespace {

// A base that echoes the last command's wheel speeds as its measured ones.
class EchoBase final : public BaseBackend {
 public:
  void write(double t_s, const WheelCommand& cmd) override {
    status_.valid = true;
    status_.link_ok = true;
    status_.t_received_s = t_s;
    status_.w_meas_radps = cmd.enable ? cmd.w_radps : std::array<double, 4>{};
    ++status_.commands_sent;
  }
  BaseStatus read(double) override { return status_; }

 private:
  BaseStatus status_;
};

TEST(SeamBaseHalf, ABaseIsDrivenThroughTheInterfaceAlone) {
  EchoBase echo;
  BaseBackend& base = echo;
  EXPECT_FALSE(base.read(0.0).valid);
  WheelCommand cmd;
  // protocol.md WHEEL_CMD: a timeout of 100 ms is the firmware's default.
  EXPECT_EQ(cmd.timeout_ms, 100);
  EXPECT_FALSE(cmd.enable);
  cmd.w_radps = {1.0, -2.0, 3.0, -4.0};
  cmd.enable = true;
  base.write(0.5, cmd);
  const BaseStatus st = base.read(0.5);
  EXPECT_TRUE(st.valid);
  EXPECT_EQ(st.w_meas_radps[3], -4.0);
  EXPECT_EQ(st.commands_sent, 1U);
  cmd.enable = false;  // disabled: wheels held at zero
  base.write(0.6, cmd);
  EXPECT_EQ(base.read(0.6).w_meas_radps[0], 0.0);
}

}  // namespace
}  // namespace canefollow
