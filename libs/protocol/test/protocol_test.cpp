#include "canefollow/protocol/protocol.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string_view>
#include <vector>

namespace canefollow::protocol {
namespace {

using Bytes = std::vector<std::uint8_t>;

template <typename Msg>
Bytes frame_of(const Msg& m, std::uint8_t seq) {
  std::array<std::uint8_t, kMaxWireFrameSize> buf{};
  const std::size_t n = encode_frame(m, seq, buf);
  return Bytes(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
}

std::vector<Message> feed_all(StreamDecoder& d, const Bytes& bytes) {
  std::vector<Message> out;
  d.feed(bytes, [&](const Message& m) { out.push_back(m); });
  return out;
}

TEST(Crc16, CheckValueOf123456789Is29B1) {
  // The catalogue check value of CRC-16/CCITT-FALSE (protocol.md).
  constexpr std::string_view kCheck = "123456789";
  Bytes data(kCheck.begin(), kCheck.end());
  EXPECT_EQ(crc16_ccitt_false(data), 0x29B1);
}

TEST(Crc16, EmptyInputGivesInitValue) {
  EXPECT_EQ(crc16_ccitt_false({}), 0xFFFF);
}

TEST(Cobs, EncodesZerosAsCodeBytes) {
  // Textbook examples (Cheshire & Baker): 00 -> 01 01; 11 22 00 33 -> 03 11 22 02 33.
  std::array<std::uint8_t, 8> out{};
  const Bytes a{0x00};
  ASSERT_EQ(cobs_encode(a, out), 2u);
  EXPECT_EQ(out[0], 0x01);
  EXPECT_EQ(out[1], 0x01);
  const Bytes b{0x11, 0x22, 0x00, 0x33};
  ASSERT_EQ(cobs_encode(b, out), 5u);
  EXPECT_EQ(Bytes(out.begin(), out.begin() + 5), (Bytes{0x03, 0x11, 0x22, 0x02, 0x33}));
}

TEST(Cobs, RoundTripsLongRunsWithoutZeros) {
  Bytes in(600);
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = static_cast<std::uint8_t>(1 + i % 255);
  in[300] = 0;
  Bytes enc(cobs_max_encoded_size(in.size()));
  const std::size_t n = cobs_encode(in, enc);
  ASSERT_GT(n, 0u);
  for (std::size_t i = 0; i < n; ++i) ASSERT_NE(enc[i], 0) << i;
  Bytes dec(in.size());
  const CobsResult r = cobs_decode(std::span(enc.data(), n), dec);
  ASSERT_TRUE(r.ok);
  ASSERT_EQ(r.size, in.size());
  EXPECT_EQ(dec, in);
}

TEST(Cobs, RejectsCodeRunningPastTheEnd) {
  Bytes out(8);
  EXPECT_FALSE(cobs_decode(Bytes{0x05, 0x11, 0x22}, out).ok);
}

TEST(Cobs, EncodeRefusesTooSmallOutput) {
  std::array<std::uint8_t, 3> out{};
  EXPECT_EQ(cobs_encode(Bytes{1, 2, 3}, out), 0u);
}

TEST(TestVectors, PingSeq0NonceDeadbeefMatchesSpecBytes) {
  // protocol.md "Test vectors".
  const Bytes expected{0x02, 0x02, 0x07, 0xef, 0xbe, 0xad, 0xde, 0x3b, 0x71, 0x00};
  EXPECT_EQ(frame_of(Ping{0xDEADBEEF}, 0), expected);
}

TEST(TestVectors, WheelCmdSeq7MatchesSpecBytes) {
  // protocol.md "Test vectors".
  const Bytes expected{0x03, 0x01, 0x07, 0x01, 0x03, 0x80, 0x3f, 0x01, 0x03,
                       0x20, 0xc0, 0x01, 0x01, 0x01, 0x01, 0x01, 0x04, 0x80,
                       0x40, 0x01, 0x02, 0x64, 0x03, 0xe3, 0xcd, 0x00};
  WheelCmd cmd;
  cmd.w_radps = {1.0f, -2.5f, 0.0f, 4.0f};
  cmd.flags = kCmdFlagEnable;
  cmd.timeout_ms = 100;
  EXPECT_EQ(frame_of(cmd, 7), expected);
}

TEST(TestVectors, SpecBytesDecodeToTheSpecMessages) {
  StreamDecoder d;
  const Bytes wire{0x02, 0x02, 0x07, 0xef, 0xbe, 0xad, 0xde, 0x3b, 0x71, 0x00, 0x03, 0x01,
                   0x07, 0x01, 0x03, 0x80, 0x3f, 0x01, 0x03, 0x20, 0xc0, 0x01, 0x01, 0x01,
                   0x01, 0x01, 0x04, 0x80, 0x40, 0x01, 0x02, 0x64, 0x03, 0xe3, 0xcd, 0x00};
  const auto msgs = feed_all(d, wire);
  ASSERT_EQ(msgs.size(), 2u);
  EXPECT_EQ(msgs[0].type, MsgType::kPing);
  EXPECT_EQ(msgs[0].seq, 0);
  EXPECT_EQ(msgs[0].ping.nonce, 0xDEADBEEFu);
  EXPECT_EQ(msgs[1].type, MsgType::kWheelCmd);
  EXPECT_EQ(msgs[1].seq, 7);
  EXPECT_EQ(msgs[1].wheel_cmd.w_radps, (std::array<float, 4>{1.0f, -2.5f, 0.0f, 4.0f}));
  EXPECT_TRUE(msgs[1].wheel_cmd.enable());
  EXPECT_FALSE(msgs[1].wheel_cmd.estop());
  EXPECT_EQ(msgs[1].wheel_cmd.timeout_ms, 100);
}

TEST(Messages, FrameSizesFollowPayloadSizes) {
  // Raw = 4 + payload; COBS adds one code byte when the raw frame has no run >= 254; plus 0x00.
  EXPECT_EQ(frame_of(Ping{1}, 0).size(), 4u + 4u + 2u);
  EXPECT_EQ(frame_of(WheelCmd{}, 0).size(), 4u + 20u + 2u);
  EXPECT_EQ(frame_of(Status{}, 0).size(), 4u + 36u + 2u);
  EXPECT_EQ(frame_of(Pong{}, 0).size(), 4u + 8u + 2u);
  EXPECT_LE(frame_of(Status{}, 0).size(), kMaxWireFrameSize);
}

TEST(Messages, EveryMessageRoundTrips) {
  WheelCmd cmd;
  cmd.w_radps = {0.5f, -48.0f, 1e-7f, 33.25f};
  cmd.flags = kCmdFlagEnable | kCmdFlagEstop;
  cmd.timeout_ms = 250;
  Status st;
  st.mcu_time_us = 0xFEDCBA98;
  st.w_radps = {-1.5f, 2.0f, 3.75f, -0.0f};
  st.force_n = {12.5f, -3.0f, 98.1f};
  st.flags = kStatusFlagWatchdog | kStatusFlagRemoteStop;
  st.rx_errors = 65535;
  const Ping ping{0x01020304};
  const Pong pong{0xCAFEF00D, 123456789};

  Bytes wire;
  for (const auto& f : {frame_of(cmd, 0), frame_of(ping, 1), frame_of(st, 2), frame_of(pong, 3)}) {
    wire.insert(wire.end(), f.begin(), f.end());
  }
  StreamDecoder d;
  const auto msgs = feed_all(d, wire);
  ASSERT_EQ(msgs.size(), 4u);
  EXPECT_EQ(msgs[0].type, MsgType::kWheelCmd);
  EXPECT_EQ(msgs[0].wheel_cmd.w_radps, cmd.w_radps);
  EXPECT_EQ(msgs[0].wheel_cmd.flags, cmd.flags);
  EXPECT_EQ(msgs[0].wheel_cmd.timeout_ms, 250);
  EXPECT_EQ(msgs[1].type, MsgType::kPing);
  EXPECT_EQ(msgs[1].ping.nonce, ping.nonce);
  EXPECT_EQ(msgs[2].type, MsgType::kStatus);
  EXPECT_EQ(msgs[2].status.mcu_time_us, st.mcu_time_us);
  EXPECT_EQ(msgs[2].status.w_radps, st.w_radps);
  EXPECT_EQ(msgs[2].status.force_n, st.force_n);
  EXPECT_EQ(msgs[2].status.flags, st.flags);
  EXPECT_EQ(msgs[2].status.rx_errors, st.rx_errors);
  EXPECT_EQ(msgs[3].type, MsgType::kPong);
  EXPECT_EQ(msgs[3].pong.nonce, pong.nonce);
  EXPECT_EQ(msgs[3].pong.mcu_time_us, pong.mcu_time_us);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(msgs[i].seq, i);
  EXPECT_EQ(d.stats().frames_ok, 4u);
  EXPECT_EQ(d.stats().dropped_total(), 0u);
  EXPECT_EQ(d.stats().lost_frames, 0u);
}

TEST(Messages, TimeoutZeroMeansDefault100Ms) {
  WheelCmd cmd;
  cmd.timeout_ms = 0;
  EXPECT_EQ(cmd.effective_timeout_ms(), 100);
  cmd.timeout_ms = 40;
  EXPECT_EQ(cmd.effective_timeout_ms(), 40);
}

TEST(StreamDecoder, ByteByByteChunksGiveTheSameMessages) {
  const Bytes wire = frame_of(Pong{7, 8}, 9);
  StreamDecoder d;
  std::vector<Message> got;
  for (const std::uint8_t b : wire) {
    d.feed(std::span(&b, 1), [&](const Message& m) { got.push_back(m); });
  }
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].pong.nonce, 7u);
}

TEST(StreamDecoder, RepeatedDelimitersAreNotCounted) {
  StreamDecoder d;
  Bytes wire{0, 0, 0};
  const Bytes f = frame_of(Ping{1}, 0);
  wire.insert(wire.end(), f.begin(), f.end());
  wire.push_back(0);
  EXPECT_EQ(feed_all(d, wire).size(), 1u);
  EXPECT_EQ(d.stats().dropped_total(), 0u);
}

TEST(StreamDecoder, BadCrcIsDroppedAndCounted) {
  Bytes f = frame_of(Ping{0xDEADBEEF}, 0);
  f[3] ^= 0x01;  // nonce byte, never becomes 0
  StreamDecoder d;
  EXPECT_TRUE(feed_all(d, f).empty());
  EXPECT_EQ(d.stats().dropped_bad_crc, 1u);
  EXPECT_EQ(d.stats().dropped_total(), 1u);
}

// Builds a wire frame by hand with a correct CRC (for types and lengths encode_frame won't make).
Bytes raw_frame(std::uint8_t type, std::uint8_t seq, const Bytes& payload) {
  Bytes raw{type, seq};
  raw.insert(raw.end(), payload.begin(), payload.end());
  const std::uint16_t crc = crc16_ccitt_false(raw);
  raw.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  raw.push_back(static_cast<std::uint8_t>(crc >> 8));
  Bytes enc(cobs_max_encoded_size(raw.size()) + 1);
  const std::size_t n = cobs_encode(raw, enc);
  enc.resize(n);
  enc.push_back(0);
  return enc;
}

TEST(StreamDecoder, UnknownTypeIsDroppedAndCounted) {
  StreamDecoder d;
  EXPECT_TRUE(feed_all(d, raw_frame(0x42, 0, Bytes{1, 2, 3, 4})).empty());
  EXPECT_EQ(d.stats().dropped_unknown_type, 1u);
}

TEST(StreamDecoder, WrongPayloadLengthIsDroppedAndCounted) {
  StreamDecoder d;
  EXPECT_TRUE(feed_all(d, raw_frame(0x02, 0, Bytes{1, 2, 3})).empty());  // PING needs 4
  EXPECT_EQ(d.stats().dropped_wrong_length, 1u);
}

TEST(StreamDecoder, TooShortAndCobsErrorsAreCounted) {
  StreamDecoder d;
  EXPECT_TRUE(feed_all(d, Bytes{0x02, 0x05, 0x00}).empty());        // decodes to 1 byte
  EXPECT_TRUE(feed_all(d, Bytes{0x09, 0x05, 0x06, 0x00}).empty());  // code past the end
  EXPECT_EQ(d.stats().dropped_too_short, 1u);
  EXPECT_EQ(d.stats().dropped_cobs, 1u);
}

TEST(StreamDecoder, OversizeBlockIsCountedOnceAndTheNextFrameDecodes) {
  StreamDecoder d;
  Bytes wire(500, 0x55);
  wire.push_back(0);
  const Bytes f = frame_of(Ping{3}, 0);
  wire.insert(wire.end(), f.begin(), f.end());
  const auto msgs = feed_all(d, wire);
  ASSERT_EQ(msgs.size(), 1u);
  EXPECT_EQ(msgs[0].ping.nonce, 3u);
  EXPECT_EQ(d.stats().dropped_oversize, 1u);
  EXPECT_EQ(d.stats().dropped_total(), 1u);
}

TEST(StreamDecoder, PartialFrameAtStartIsDroppedThenFramesDecode) {
  // Joining mid-frame: the tail of a frame, then two whole frames.
  const Bytes f = frame_of(Status{}, 4);
  Bytes wire(f.begin() + 10, f.end());
  const Bytes g = frame_of(Status{}, 5);
  const Bytes h = frame_of(Status{}, 6);
  wire.insert(wire.end(), g.begin(), g.end());
  wire.insert(wire.end(), h.begin(), h.end());
  StreamDecoder d;
  EXPECT_EQ(feed_all(d, wire).size(), 2u);
  EXPECT_EQ(d.stats().dropped_total(), 1u);
  EXPECT_EQ(d.stats().lost_frames, 0u);
}

TEST(StreamDecoder, SeqGapsAreCountedAcrossWraparound) {
  // Sender seq 250..255, 0..9 with 253, 254 and 2 missing: 3 lost frames.
  StreamDecoder d;
  Bytes wire;
  int sent = 0;
  for (int s = 250; s < 250 + 16; ++s) {
    const auto seq = static_cast<std::uint8_t>(s & 0xFF);
    if (seq == 253 || seq == 254 || seq == 2) continue;
    const Bytes f = frame_of(Ping{static_cast<std::uint32_t>(s)}, seq);
    wire.insert(wire.end(), f.begin(), f.end());
    ++sent;
  }
  EXPECT_EQ(feed_all(d, wire).size(), static_cast<std::size_t>(sent));
  EXPECT_EQ(d.stats().lost_frames, 3u);
  EXPECT_EQ(d.stats().dropped_total(), 0u);
}

TEST(StreamDecoder, WrapFrom255To0IsNotAGap) {
  StreamDecoder d;
  Bytes wire = frame_of(Ping{1}, 255);
  const Bytes f = frame_of(Ping{2}, 0);
  wire.insert(wire.end(), f.begin(), f.end());
  EXPECT_EQ(feed_all(d, wire).size(), 2u);
  EXPECT_EQ(d.stats().lost_frames, 0u);
}

TEST(StreamDecoder, ResetSequenceForgetsTheLastSeq) {
  StreamDecoder d;
  feed_all(d, frame_of(Ping{1}, 100));
  d.reset_sequence();
  feed_all(d, frame_of(Ping{2}, 0));  // the sender restarted
  EXPECT_EQ(d.stats().lost_frames, 0u);
}

TEST(StreamDecoder, SeededRandomGarbageNeverCrashesAndIsCounted) {
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> chunk(1, 64);
  StreamDecoder d;
  std::size_t good = 0;
  std::size_t blocks = 0;  // non-empty blocks ended by a delimiter
  bool in_block = false;
  for (int i = 0; i < 2000; ++i) {
    Bytes junk(static_cast<std::size_t>(chunk(rng)));
    for (auto& b : junk) {
      // One zero in 16 on average, so blocks of every length occur.
      b = (byte(rng) < 16) ? 0 : static_cast<std::uint8_t>(byte(rng));
      if (b == 0) {
        if (in_block) ++blocks;
        in_block = false;
      } else {
        in_block = true;
      }
    }
    d.feed(junk, [&](const Message&) { ++good; });
  }
  // Every non-empty block is either a good frame (astronomically unlikely) or counted.
  EXPECT_EQ(d.stats().frames_ok + d.stats().dropped_total(), blocks);
  EXPECT_EQ(good, d.stats().frames_ok);
  EXPECT_GT(d.stats().dropped_total(), 1000u);
  // The link survives: a clean frame after the garbage decodes.
  const Bytes tail{0};
  d.feed(tail, [](const Message&) {});
  const Bytes f = frame_of(Ping{77}, 0);
  std::uint32_t nonce = 0;
  d.feed(f, [&](const Message& m) { nonce = m.ping.nonce; });
  EXPECT_EQ(nonce, 77u);
}

TEST(StreamDecoder, SeededBitFlipsAreAllDetected) {
  // A single bit flip in a frame either breaks COBS, or changes the decoded bytes: CRC-16
  // detects every single-bit error, so no flipped frame is ever accepted.
  std::mt19937 rng(2024);
  Status st;
  st.mcu_time_us = 424242;
  st.w_radps = {1.0f, 2.0f, -3.0f, 4.5f};
  st.force_n = {5.0f, -6.0f, 70.0f};
  st.flags = 3;
  StreamDecoder d;
  const int kFrames = 3001;
  int flipped = 0;
  std::size_t good = 0;
  for (int i = 0; i < kFrames; ++i) {
    Bytes f = frame_of(st, static_cast<std::uint8_t>(i & 0xFF));
    const bool flip = (i % 3) == 1;  // never the first or last frame
    if (flip) {
      std::uniform_int_distribution<std::size_t> pos(0, f.size() - 2);  // not the delimiter
      const std::size_t p = pos(rng);
      f[p] = static_cast<std::uint8_t>(f[p] ^ (1u << (rng() % 8)));
      ++flipped;
    }
    d.feed(f, [&](const Message& m) {
      ++good;
      EXPECT_EQ(m.status.mcu_time_us, st.mcu_time_us);
      EXPECT_EQ(m.status.w_radps, st.w_radps);
    });
  }
  // A flip that makes a byte 0x00 splits one frame into two blocks, so drops >= flips.
  EXPECT_EQ(good, static_cast<std::size_t>(kFrames - flipped));
  EXPECT_GE(d.stats().dropped_total(), static_cast<std::uint32_t>(flipped));
  // Every flipped frame left a hole in seq.
  EXPECT_EQ(d.stats().lost_frames, static_cast<std::uint32_t>(flipped));
}

}  // namespace
}  // namespace canefollow::protocol
