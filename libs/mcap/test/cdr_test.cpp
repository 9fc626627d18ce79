// The CDR encoder against bytes worked out by hand from the XCDR1 rules (DDS-XTypes 1.3,
// 7.4.1 "Extended CDR Representation (encoding version 1)": primitives aligned to their size
// from the start of the payload after the 4-byte encapsulation header; strings as a uint32
// length counting the NUL, the bytes, the NUL; sequences as a uint32 count, then elements).
#include "canefollow/mcap/cdr.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "canefollow/mcap/ros2_messages.hpp"

namespace canefollow::mcap {
namespace {

std::vector<std::uint8_t> bytes(const CdrWriter& w) {
  return {w.data().begin(), w.data().end()};
}

TEST(Cdr, EmptyMessageIsTheEncapsulationHeader) {
  CdrWriter w;
  // CDR_LE (0x0001, big-endian on the wire) and options 0: RTPS SerializedPayloadHeader.
  EXPECT_EQ(bytes(w), (std::vector<std::uint8_t>{0x00, 0x01, 0x00, 0x00}));
}

TEST(Cdr, Vector3StampedByHand) {
  CdrWriter w;
  ros2::encode_vector3_stamped(w, {1, 2}, "odom", {1.0, -2.0, 0.5});
  const std::vector<std::uint8_t> expected = {
      0x00, 0x01, 0x00, 0x00,                          // encapsulation: CDR_LE
      0x01, 0x00, 0x00, 0x00,                          // stamp.sec = 1      (offset 0)
      0x02, 0x00, 0x00, 0x00,                          // stamp.nanosec = 2  (offset 4)
      0x05, 0x00, 0x00, 0x00,                          // frame_id length 5 with the NUL
      'o',  'd',  'o',  'm',  0x00,                    // offsets 12..16
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,        // pad 17..23 to the 8-byte float64
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xF0, 0x3F,  // 1.0 (IEEE 754: 0x3FF0000000000000)
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xC0,  // -2.0 (0xC000000000000000)
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xE0, 0x3F,  // 0.5 (0x3FE0000000000000)
  };
  EXPECT_EQ(bytes(w), expected);
}

TEST(Cdr, LogAlignsTheStringAfterAByte) {
  CdrWriter w;
  ros2::Log log;
  log.stamp = {3, 0};
  log.level = 30;  // WARN
  log.name = "s";
  log.msg = "";
  log.file = "";
  log.function = "";
  log.line = 7;
  ros2::encode_log(w, log);
  const std::vector<std::uint8_t> expected = {
      0x00, 0x01, 0x00, 0x00,                          // header
      0x03, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // stamp 3 s, 0 ns (offsets 0..7)
      0x1E,                                            // level 30 (offset 8)
      0x00, 0x00, 0x00,                                // pad 9..11 to the uint32 length
      0x02, 0x00, 0x00, 0x00, 's',  0x00,              // name "s" (offsets 12..17)
      0x00, 0x00,                                      // pad 18..19
      0x01, 0x00, 0x00, 0x00, 0x00,                    // msg "" (20..24): length 1, the NUL
      0x00, 0x00, 0x00,                                // pad 25..27
      0x01, 0x00, 0x00, 0x00, 0x00,                    // file "" (28..32)
      0x00, 0x00, 0x00,                                // pad 33..35
      0x01, 0x00, 0x00, 0x00, 0x00,                    // function "" (36..40)
      0x00, 0x00, 0x00,                                // pad 41..43
      0x07, 0x00, 0x00, 0x00,                          // line 7 (44..47)
  };
  EXPECT_EQ(bytes(w), expected);
}

TEST(Cdr, JointStateSequencesCountElements) {
  CdrWriter w;
  const std::string_view names[] = {"a"};
  const double v[] = {2.0};
  ros2::encode_joint_state(w, {0, 0}, "", names, {}, v, {});
  const std::vector<std::uint8_t> expected = {
      0x00, 0x01, 0x00, 0x00,                          // header
      0,    0,    0,    0,    0,    0,    0,    0,     // stamp (0..7)
      0x01, 0x00, 0x00, 0x00, 0x00,                    // frame_id "" (8..12)
      0x00, 0x00, 0x00,                                // pad 13..15
      0x01, 0x00, 0x00, 0x00,                          // name: 1 element (16..19)
      0x02, 0x00, 0x00, 0x00, 'a',  0x00,              // "a" (20..25)
      0x00, 0x00,                                      // pad 26..27
      0x00, 0x00, 0x00, 0x00,                          // position: 0 elements (28..31)
      0x01, 0x00, 0x00, 0x00,                          // velocity: 1 element (32..35)
      0x00, 0x00, 0x00, 0x00,                          // pad 36..39 to the float64
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x40,  // 2.0 (40..47)
      0x00, 0x00, 0x00, 0x00,                          // effort: 0 elements
  };
  EXPECT_EQ(bytes(w), expected);
}

TEST(Cdr, ResetKeepsNoOldBytes) {
  CdrWriter w;
  w.f64(1.0);
  w.reset();
  w.u8(5);
  EXPECT_EQ(bytes(w), (std::vector<std::uint8_t>{0x00, 0x01, 0x00, 0x00, 0x05}));
}

}  // namespace
}  // namespace canefollow::mcap
