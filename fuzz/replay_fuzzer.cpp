// libFuzzer harness: the readers of `canefollow replay` (apps/canefollow/replay_io.hpp) on
// arbitrary file text; built twice, as fuzz_replay_log (log.csv, parse_replay_log) and
// fuzz_replay_detections (detections.csv, parse_replay_detections), chosen by
// CANEFOLLOW_FUZZ_DETECTIONS. Beyond "no crash, no UB, no hang", it checks what
// replay_io.hpp promises:
// - damaged input is refused with ReplayInputError only, its message one printable line;
// - what is accepted holds its stated invariants (finite values, t_s strictly increasing in
//   log.csv, tick_t_s never decreasing and no capture after its tick in detections.csv,
//   non-negative ids and corners within kMaxPixel).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string_view>

#include "replay_io.hpp"

namespace {

void check(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "replay_fuzzer: broken: %s\n", what);
  std::abort();
}

bool printable_line(const char* s) {
  for (; *s != '\0'; ++s) {
    const auto c = static_cast<unsigned char>(*s);
    if (c < 0x20 || c == 0x7F) return false;
  }
  return true;
}

#ifndef CANEFOLLOW_FUZZ_DETECTIONS
void check_log(const canefollow::ReplayLog& log) {
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    const canefollow::ReplayLogRow& r = log.rows[i];
    check(std::isfinite(r.t_s), "log t_s not finite");
    check(i == 0 || r.t_s > log.rows[i - 1].t_s, "log t_s not strictly increasing");
    for (const double w : r.meas_w_radps) check(std::isfinite(w), "log wheel speed not finite");
    for (const double v : r.true_phc) check(!std::isinf(v), "log true_phc infinite");
    for (const double v : r.true_body) check(!std::isinf(v), "log true_body infinite");
  }
  check(log.nan_wheel_speeds <= 4 * log.rows.size(), "more NaN wheel speeds than cells");
}
#else
void check_detections(const canefollow::ReplayDetections& d) {
  for (std::size_t i = 0; i < d.rows.size(); ++i) {
    const canefollow::ReplayDetection& r = d.rows[i];
    check(std::isfinite(r.t_s) && std::isfinite(r.tick_t_s), "detection time not finite");
    check(r.t_s <= r.tick_t_s, "detection captured after its tick");
    check(i == 0 || r.tick_t_s >= d.rows[i - 1].tick_t_s, "detection tick_t_s decreasing");
    check(r.camera >= 0 && r.tag_id >= 0 && r.hamming >= 0, "detection id negative");
    check(std::isfinite(r.decision_margin), "detection decision_margin not finite");
    for (const double c : r.corners_px) {
      check(std::isfinite(c) && std::abs(c) <= canefollow::ReplayDetection::kMaxPixel,
            "detection corner not finite or beyond kMaxPixel");
    }
  }
}
#endif

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
#ifndef CANEFOLLOW_FUZZ_DETECTIONS
    check_log(canefollow::parse_replay_log(text));
#else
    check_detections(canefollow::parse_replay_detections(text));
#endif
  } catch (const canefollow::ReplayInputError& e) {
    check(printable_line(e.what()), "error message is not one printable line");
    check(std::strlen(e.what()) < 1024, "error message longer than 1023 characters");
  }
  return 0;
}
