// The readers of `canefollow replay` (replay_io.hpp) on intact and damaged text: what cannot
// be replayed is refused naming the file, line, column and value; a run cut short mid-row and
// blank lines are skipped and counted. Each damage below was accepted by the former reader
// (non-numbers read as 0 by strtod, short rows dropped silently, time running backwards, a
// NaN camera index cast to int).
#include "replay_io.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

namespace canefollow {
namespace {

// The columns the log reader needs, among others it ignores (as in a real log.csv).
const std::string kLogHeader =
    "t_s,true_body_x_m,true_body_y_m,true_body_theta_rad,true_phc_x_m,true_phc_y_m,"
    "true_phc_theta_rad,meas_w1_radps,meas_w2_radps,meas_w3_radps,meas_w4_radps,segment\n";

std::string log_row(double t_s, const std::string& w2 = "2") {
  return std::to_string(t_s) + ",0.5,0.1,0.01,0.45,0.12,0.02,1," + w2 + ",3,4,walk\n";
}

std::string good_log(int rows) {
  std::string s = kLogHeader;
  for (int i = 0; i < rows; ++i) s += log_row(0.25 * i);
  return s;
}

const std::string kDetHeader =
    "t_s,camera,tag_id,leg,used,decision_margin,verdict,tick_t_s,hamming,c0_u_px,c0_v_px,"
    "c1_u_px,c1_v_px,c2_u_px,c2_v_px,c3_u_px,c3_v_px\n";

std::string det_row(double tick_s, const std::string& camera = "1", const std::string& u0 = "10") {
  return std::to_string(tick_s - 0.02) + "," + camera + ",2,right,1,50.5,used," +
         std::to_string(tick_s) + ",0," + u0 + ",20,30,20,30,40,10,40\n";
}

/// The error's fields, or "accepted".
struct Refusal {
  std::size_t line = 0;
  std::string column, value, what;
};
template <class F>
Refusal refusal(F&& f) {
  try {
    f();
  } catch (const ReplayInputError& e) {
    return {e.line(), e.column(), e.value(), e.what()};
  }
  return {0, "", "", "accepted"};
}

TEST(ReplayLogReader, ReadsEveryTickWithItsValues) {
  const ReplayLog log = parse_replay_log(good_log(5));
  ASSERT_EQ(log.rows.size(), 5u);
  EXPECT_EQ(log.rows[3].t_s, 0.75);
  EXPECT_EQ(log.rows[3].meas_w_radps[1], 2.0);
  EXPECT_EQ(log.rows[3].true_phc[1], 0.12);
  EXPECT_EQ(log.rows[3].true_body[2], 0.01);
  EXPECT_FALSE(log.torn_last_row);
  EXPECT_EQ(log.blank_lines, 0u);
}

TEST(ReplayLogReader, AcceptsNanGroundTruthAndCrLfLineEnds) {
  // A recording of the real robot has no ground truth (nan); Windows tools add \r.
  std::string text = kLogHeader +
                     "0,nan,nan,nan,nan,nan,nan,1,2,3,4,\r\n0.5,nan,nan,nan,nan,nan,"
                     "nan,1,2,3,4,\r\n";
  const ReplayLog log = parse_replay_log(text);
  ASSERT_EQ(log.rows.size(), 2u);
  EXPECT_TRUE(std::isnan(log.rows[1].true_phc[0]));
  EXPECT_EQ(log.rows[1].meas_w_radps[3], 4.0);
}

TEST(ReplayLogReader, RefusesANonNumberNamingLineColumnAndValue) {
  std::string text = kLogHeader + log_row(0) + log_row(0.25, "abc") + log_row(0.5);
  const Refusal r = refusal([&] { parse_replay_log(text, "runs/x/log.csv"); });
  EXPECT_EQ(r.line, 3u);  // the header is line 1
  EXPECT_EQ(r.column, "meas_w2_radps");
  EXPECT_EQ(r.value, "abc");
  EXPECT_EQ(r.what.rfind("runs/x/log.csv:3: column meas_w2_radps: 'abc' is not a number", 0), 0u)
      << r.what;
  // Half a number, an empty cell, an infinity and an overflow are no better.
  for (const char* bad : {"1.5x", "", "inf", "1e999", " 1"}) {
    text = kLogHeader + log_row(0, bad);
    EXPECT_EQ(refusal([&] { parse_replay_log(text); }).column, "meas_w2_radps") << bad;
  }
}

TEST(ReplayLogReader, RefusesAShortOrLongRowInsideTheFile) {
  // Every other row cut in half: the former reader dropped them (301 of 601 ticks) silently.
  std::string text = kLogHeader + log_row(0) + "0.25,0.5,0.1\n" + log_row(0.5);
  Refusal r = refusal([&] { parse_replay_log(text); });
  EXPECT_EQ(r.line, 3u);
  EXPECT_NE(r.what.find("has 3 cells; the header has 12"), std::string::npos) << r.what;
  text = kLogHeader + log_row(0) + "0.25,0.5,0.1,0,0,0,0,1,2,3,4,walk,extra\n";
  r = refusal([&] { parse_replay_log(text); });
  EXPECT_EQ(r.line, 3u);
  // A short row that ends with a line end is damage too, even as the last row.
  text = kLogHeader + log_row(0) + "0.25,0.5,0.1\n";
  EXPECT_EQ(refusal([&] { parse_replay_log(text); }).line, 3u);
}

TEST(ReplayLogReader, SkipsAndCountsALastRowCutShortAndBlankLines) {
  // A run killed mid-write leaves its last row without a line end and without its last cells.
  const std::string text = kLogHeader + log_row(0) + "\n" + log_row(0.25) + "0.5,0.5,0.1,0.0";
  const ReplayLog log = parse_replay_log(text);
  EXPECT_EQ(log.rows.size(), 2u);
  EXPECT_TRUE(log.torn_last_row);
  EXPECT_EQ(log.blank_lines, 1u);
}

TEST(ReplayLogReader, RefusesTimeThatDoesNotIncrease) {
  std::string text = kLogHeader + log_row(0) + log_row(0.5) + log_row(0.25);
  Refusal r = refusal([&] { parse_replay_log(text); });
  EXPECT_EQ(r.line, 4u);
  EXPECT_EQ(r.column, "t_s");
  EXPECT_NE(r.what.find("is not after the previous row's 0.5"), std::string::npos) << r.what;
  text = kLogHeader + log_row(0) + log_row(0);  // a repeated tick
  EXPECT_EQ(refusal([&] { parse_replay_log(text); }).line, 3u);
  text = kLogHeader + "nan,0,0,0,0,0,0,1,2,3,4,\n";  // a tick needs a time
  EXPECT_EQ(refusal([&] { parse_replay_log(text); }).column, "t_s");
}

TEST(ReplayLogReader, CountsNanWheelSpeedsReadAsZero) {
  const ReplayLog log = parse_replay_log(kLogHeader + log_row(0, "nan"));
  ASSERT_EQ(log.rows.size(), 1u);
  EXPECT_EQ(log.rows[0].meas_w_radps[1], 0.0);
  EXPECT_EQ(log.nan_wheel_speeds, 1u);
}

TEST(ReplayLogReader, RefusesAMissingHeaderOrColumn) {
  EXPECT_EQ(refusal([] { parse_replay_log(""); }).line, 1u);
  EXPECT_EQ(refusal([] { parse_replay_log("\n1,2\n"); }).line, 1u);
  const Refusal r = refusal([] { parse_replay_log("t_s,meas_w1_radps\n0,1\n"); });
  EXPECT_EQ(r.line, 1u);
  EXPECT_NE(r.what.find("no column 'meas_w2_radps'"), std::string::npos) << r.what;
  const std::string twice = "t_s," + kLogHeader;
  EXPECT_NE(refusal([&] { parse_replay_log(twice); }).what.find("appears twice"),
            std::string::npos);
}

TEST(ReplayDetectionsReader, ReadsEveryDetection) {
  const ReplayDetections d =
      parse_replay_detections(kDetHeader + det_row(0.1) + det_row(0.1, "3") + det_row(0.2));
  ASSERT_EQ(d.rows.size(), 3u);
  EXPECT_EQ(d.rows[1].camera, 3);
  EXPECT_EQ(d.rows[1].tag_id, 2);
  EXPECT_EQ(d.rows[1].decision_margin, 50.5);
  EXPECT_EQ(d.rows[2].tick_t_s, std::stod(std::to_string(0.2)));
  EXPECT_EQ(d.rows[2].corners_px[7], 40.0);
}

TEST(ReplayDetectionsReader, RefusesACameraIndexThatIsNotASmallInteger) {
  // A NaN camera index was cast to int (undefined behaviour); a huge one likewise.
  for (const char* bad : {"nan", "1e300", "2.5", "-1", "99999999999", "", "x"}) {
    const std::string text = kDetHeader + det_row(0.1) + det_row(0.2, bad);
    const Refusal r = refusal([&] { parse_replay_detections(text); });
    EXPECT_EQ(r.line, 3u) << bad;
    EXPECT_EQ(r.column, "camera") << bad;
  }
}

TEST(ReplayDetectionsReader, RefusesBadCornersAndTicksGoingBackwards) {
  std::string text = kDetHeader + det_row(0.1, "1", "nan");
  EXPECT_EQ(refusal([&] { parse_replay_detections(text); }).column, "c0_u_px");
  text = kDetHeader + det_row(0.1, "1", "2e6");
  EXPECT_EQ(refusal([&] { parse_replay_detections(text); }).column, "c0_u_px");
  text = kDetHeader + det_row(0.2) + det_row(0.1);
  const Refusal r = refusal([&] { parse_replay_detections(text); });
  EXPECT_EQ(r.line, 3u);
  EXPECT_EQ(r.column, "tick_t_s");
}

// Found by fuzz/replay_fuzzer.cpp: a capture time after its tick (t_s 2 for tick 0.0417) was
// accepted, though replay_io.hpp lists it as refused (no tick uses a frame not yet captured).
TEST(ReplayDetectionsReader, RefusesACaptureAfterItsTick) {
  std::string row = det_row(0.2);
  row.replace(0, row.find(','), "0.3");  // t_s 0.3 > tick_t_s 0.2
  const Refusal r = refusal([&] { parse_replay_detections(kDetHeader + det_row(0.1) + row); });
  EXPECT_EQ(r.line, 3u) << r.what;
  EXPECT_EQ(r.column, "t_s") << r.what;
  EXPECT_NE(r.what.find("is after its tick_t_s 0.2"), std::string::npos) << r.what;
  // At its tick (no latency) is allowed.
  row = det_row(0.2);
  row.replace(0, row.find(','), std::to_string(0.2));
  EXPECT_EQ(parse_replay_detections(kDetHeader + row).rows.size(), 1u);
}

TEST(ReplayReaders, AMessageIsOnePrintableLine) {
  const std::string text =
      kLogHeader + log_row(0, std::string("a\rb\x01\xff'") + std::string(80, 'z'));
  const Refusal r = refusal([&] { parse_replay_log(text); });
  EXPECT_EQ(r.what.find_first_of("\r\n\x01\xff"), std::string::npos) << r.what;
  EXPECT_LT(r.value.size(), 60u);
}

TEST(ReplayReaders, RandomDamageIsRefusedWithTheTypedErrorOrAccepted) {
  // 3000 seeded mutations (byte flips, cuts, duplicated and deleted spans) of an intact log
  // and detections file: every outcome is an accepted file or a ReplayInputError, never
  // another exception, and whatever is accepted holds only what the header promises.
  std::mt19937 rng(13);
  const std::string logs = good_log(6);
  std::string dets = kDetHeader;
  for (int i = 0; i < 6; ++i) dets += det_row(0.25 * i, std::to_string(i % 4));
  for (int k = 0; k < 3000; ++k) {
    std::string s = k % 2 == 0 ? logs : dets;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits && !s.empty(); ++e) {
      const std::size_t at = rng() % s.size();
      switch (rng() % 4) {
        case 0:
          s[at] = static_cast<char>(rng() % 256);
          break;
        case 1:
          s.resize(at);
          break;
        case 2:
          s.insert(at, s.substr(at, rng() % 20));
          break;
        default:
          s.erase(at, rng() % 20);
      }
    }
    try {
      if (k % 2 == 0) {
        const ReplayLog log = parse_replay_log(s);
        for (std::size_t i = 0; i < log.rows.size(); ++i) {
          ASSERT_TRUE(std::isfinite(log.rows[i].t_s));
          if (i > 0) {
            ASSERT_GT(log.rows[i].t_s, log.rows[i - 1].t_s);
          }
          for (double w : log.rows[i].meas_w_radps) ASSERT_TRUE(std::isfinite(w));
        }
      } else {
        const ReplayDetections d = parse_replay_detections(s);
        for (const ReplayDetection& r : d.rows) {
          ASSERT_GE(r.camera, 0);
          for (double c : r.corners_px) ASSERT_LE(std::abs(c), ReplayDetection::kMaxPixel);
        }
      }
    } catch (const ReplayInputError&) {
    }
  }
}

}  // namespace
}  // namespace canefollow
