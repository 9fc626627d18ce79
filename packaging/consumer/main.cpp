// Uses two installed canefollow libraries and checks hand-computed values; exit 0 when all
// match. Built by packaging/test/install_test.sh against an installed prefix.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "canefollow/kinematics/mecanum.hpp"
#include "canefollow/protocol/protocol.hpp"

namespace {

int failures = 0;

void expect_near(const char* what, double got, double want) {
  if (std::abs(got - want) > 1e-9) {
    std::printf("FAIL %s: %.12g, expected %.12g\n", what, got, want);
    ++failures;
  }
}

}  // namespace

int main() {
  // Eq. 12 by hand for r = 0.05 m, a + b = 0.25 m, (vx, vy, wz) = (0.5, 0.1, 0.2):
  // RR = (vx - vy + (a+b) wz) / r = (0.5 - 0.1 + 0.05) / 0.05 = 9 rad/s,
  // RL = (vx + vy - (a+b) wz) / r = 11, FL = (vx - vy - (a+b) wz) / r = 7,
  // FR = (vx + vy + (a+b) wz) / r = 13.
  const canefollow::MecanumKinematics kin(0.05, 0.25);
  const canefollow::WheelSpeeds w = kin.inverse({0.5, 0.1, 0.2});
  expect_near("rear-right", w[canefollow::index(canefollow::Wheel::kRearRight)], 9.0);
  expect_near("rear-left", w[canefollow::index(canefollow::Wheel::kRearLeft)], 11.0);
  expect_near("front-left", w[canefollow::index(canefollow::Wheel::kFrontLeft)], 7.0);
  expect_near("front-right", w[canefollow::index(canefollow::Wheel::kFrontRight)], 13.0);

  // CRC-16/CCITT-FALSE of "123456789" is 0x29B1, the catalogued check value of the CRC.
  const std::array<std::uint8_t, 9> digits{'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  const std::uint16_t crc = canefollow::protocol::crc16_ccitt_false(digits);
  if (crc != 0x29B1) {
    std::printf("FAIL crc16: 0x%04X, expected 0x29B1\n", static_cast<unsigned>(crc));
    ++failures;
  }
  // COBS of 11 00 22 by hand: each zero becomes the distance to the next one, 02 11 02 22.
  const std::array<std::uint8_t, 3> raw{0x11, 0x00, 0x22};
  std::array<std::uint8_t, canefollow::protocol::cobs_max_encoded_size(3)> enc{};
  const std::size_t n = canefollow::protocol::cobs_encode(raw, enc);
  const std::array<std::uint8_t, 4> want{0x02, 0x11, 0x02, 0x22};
  if (n != want.size() || !std::equal(want.begin(), want.end(), enc.begin())) {
    std::printf("FAIL cobs_encode: %zu bytes\n", n);
    ++failures;
  }
  if (failures == 0) std::printf("consumer: kinematics and protocol OK\n");
  return failures == 0 ? 0 : 1;
}
