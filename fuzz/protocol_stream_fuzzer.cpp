// libFuzzer harness: the serial protocol's stream decoder (libs/protocol, spec/protocol.md),
// as the host's serial base and the firmware use it, on arbitrary bytes cut into arbitrary
// chunks. Beyond "no crash, no UB", it checks what the decoder promises:
// - every non-empty block between delimiters is either one good frame or one counted drop
//   (frames_ok + dropped_total equals the blocks, counted here independently);
// - a good frame is exactly what encode_frame() makes of the decoded message (COBS as used
//   is canonical, and the CRC covers the rest), so nothing is accepted that was not sent;
// - feeding the same bytes whole gives the same messages and counters as in chunks.
// The first input byte chooses the chunk sizes; the rest is the stream.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <span>
#include <vector>

#include "canefollow/protocol/protocol.hpp"

namespace {

namespace proto = canefollow::protocol;

// Stops the run (libFuzzer saves the input) when a promise of the decoder is broken.
void check(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "protocol_stream_fuzzer: broken: %s\n", what);
  std::abort();
}

// The wire bytes encode_frame() makes of a decoded message (without the 0x00 delimiter).
std::vector<std::uint8_t> reencode(const proto::Message& m) {
  std::array<std::uint8_t, proto::kMaxWireFrameSize> wire{};
  std::size_t n = 0;
  switch (m.type) {
    case proto::MsgType::kWheelCmd:
      n = proto::encode_frame(m.wheel_cmd, m.seq, wire);
      break;
    case proto::MsgType::kPing:
      n = proto::encode_frame(m.ping, m.seq, wire);
      break;
    case proto::MsgType::kStatus:
      n = proto::encode_frame(m.status, m.seq, wire);
      break;
    case proto::MsgType::kPong:
      n = proto::encode_frame(m.pong, m.seq, wire);
      break;
  }
  check(n >= 2 && wire[n - 1] == 0, "encode_frame of a decoded message failed");
  return {wire.begin(), wire.begin() + static_cast<std::ptrdiff_t>(n - 1)};
}

bool same_stats(const proto::DecoderStats& a, const proto::DecoderStats& b) {
  return a.frames_ok == b.frames_ok && a.dropped_cobs == b.dropped_cobs &&
         a.dropped_oversize == b.dropped_oversize && a.dropped_too_short == b.dropped_too_short &&
         a.dropped_bad_crc == b.dropped_bad_crc &&
         a.dropped_unknown_type == b.dropped_unknown_type &&
         a.dropped_wrong_length == b.dropped_wrong_length && a.lost_frames == b.lost_frames;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t chunk_seed = data[0];
  const std::span<const std::uint8_t> stream(data + 1, size - 1);

  // The blocks as the protocol defines them: the non-empty runs ended by a 0x00.
  std::vector<std::vector<std::uint8_t>> blocks;
  std::vector<std::uint8_t> current;
  for (const std::uint8_t b : stream) {
    if (b != 0) {
      current.push_back(b);
    } else if (!current.empty()) {
      blocks.push_back(current);
      current.clear();
    }
  }

  // In chunks of 1..16 bytes, sizes cycling through the seed's bits.
  proto::StreamDecoder chunked;
  std::vector<std::vector<std::uint8_t>> chunked_frames;
  std::size_t pos = 0;
  unsigned rot = 0;
  while (pos < stream.size()) {
    const std::size_t len =
        1 + ((static_cast<unsigned>(chunk_seed) >> (rot % 8)) + rot) % 16;  // 1..16
    const std::size_t n = len < stream.size() - pos ? len : stream.size() - pos;
    chunked.feed(stream.subspan(pos, n),
                 [&](const proto::Message& m) { chunked_frames.push_back(reencode(m)); });
    pos += n;
    ++rot;
  }

  // Whole, in one call.
  proto::StreamDecoder whole;
  std::vector<std::vector<std::uint8_t>> whole_frames;
  whole.feed(stream, [&](const proto::Message& m) { whole_frames.push_back(reencode(m)); });

  const proto::DecoderStats& s = chunked.stats();
  check(s.frames_ok + s.dropped_total() == blocks.size(),
        "frames_ok + dropped_total differs from the number of blocks");
  check(s.frames_ok == chunked_frames.size(), "frames_ok differs from the messages delivered");
  check(same_stats(s, whole.stats()), "chunked and whole feeding count differently");
  check(chunked_frames == whole_frames, "chunked and whole feeding deliver different messages");

  // Each good frame is byte for byte one of the blocks, in order.
  std::size_t next_block = 0;
  for (const auto& frame : chunked_frames) {
    while (next_block < blocks.size() && blocks[next_block] != frame) ++next_block;
    check(next_block < blocks.size(), "a good frame is not the encoding of its message");
    ++next_block;
  }

  // COBS round trip on the raw bytes (up to a few blocks of 254).
  if (stream.size() <= 1024) {
    std::vector<std::uint8_t> enc(proto::cobs_max_encoded_size(stream.size()));
    const std::size_t n = proto::cobs_encode(stream, enc);
    check(n > 0, "cobs_encode refused a large enough buffer");
    check(std::memchr(enc.data(), 0, n) == nullptr, "cobs_encode wrote a 0x00");
    std::vector<std::uint8_t> dec(stream.size() + 1);
    const proto::CobsResult r =
        proto::cobs_decode(std::span<const std::uint8_t>(enc.data(), n), dec);
    check(r.ok && r.size == stream.size() && std::equal(stream.begin(), stream.end(), dec.begin()),
          "cobs_decode(cobs_encode(x)) != x");
  }
  return 0;
}
