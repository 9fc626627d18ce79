#pragma once
// The serial protocol between the computer and the microcontroller, version 1
// (spec/protocol.md). Pure: no I/O, no heap, no exceptions; usable by the firmware.
//
// Wire: COBS(type | seq | payload | crc16_le) 0x00. CRC-16/CCITT-FALSE over type|seq|payload.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace canefollow::protocol {

// --- CRC and COBS --------------------------------------------------------------------------

/// CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, no reflection, xorout 0 (check 0x29B1).
std::uint16_t crc16_ccitt_false(std::span<const std::uint8_t> data);

/// Largest COBS encoding of `n` bytes (without the 0x00 delimiter).
constexpr std::size_t cobs_max_encoded_size(std::size_t n) {
  return n + n / 254 + 1;
}

/// COBS-encodes `in` into `out` (no trailing delimiter). Returns the encoded size, or 0 when
/// `out` is too small.
std::size_t cobs_encode(std::span<const std::uint8_t> in, std::span<std::uint8_t> out);

/// Decodes one COBS block (the bytes between two delimiters, none of them 0x00). Returns
/// the decoded size, or 0 on a malformed block or when `out` is too small (`ok` false).
struct CobsResult {
  std::size_t size = 0;
  bool ok = false;
};
CobsResult cobs_decode(std::span<const std::uint8_t> in, std::span<std::uint8_t> out);

// --- Messages ------------------------------------------------------------------------------

enum class MsgType : std::uint8_t {
  kWheelCmd = 0x01,  // computer -> MCU
  kPing = 0x02,      // computer -> MCU
  kStatus = 0x81,    // MCU -> computer
  kPong = 0x82,      // MCU -> computer
};

/// WHEEL_CMD flags.
inline constexpr std::uint16_t kCmdFlagEnable = 1u << 0;
inline constexpr std::uint16_t kCmdFlagEstop = 1u << 1;
/// STATUS flags.
inline constexpr std::uint16_t kStatusFlagEstop = 1u << 0;
inline constexpr std::uint16_t kStatusFlagWatchdog = 1u << 1;
inline constexpr std::uint16_t kStatusFlagMotorFault = 1u << 2;
inline constexpr std::uint16_t kStatusFlagRemoteStop = 1u << 3;

/// `timeout_ms` 0 on the wire means this.
inline constexpr std::uint16_t kDefaultTimeoutMs = 100;

struct WheelCmd {
  static constexpr MsgType kType = MsgType::kWheelCmd;
  static constexpr std::size_t kPayloadSize = 20;
  std::array<float, 4> w_radps{};  // eq. 12 order, rad/s of the wheel, + rolls forward
  std::uint16_t flags = 0;         // kCmdFlag*
  std::uint16_t timeout_ms = 0;    // 0: kDefaultTimeoutMs
  bool enable() const { return (flags & kCmdFlagEnable) != 0; }
  bool estop() const { return (flags & kCmdFlagEstop) != 0; }
  std::uint16_t effective_timeout_ms() const {
    return timeout_ms == 0 ? kDefaultTimeoutMs : timeout_ms;
  }
};

struct Ping {
  static constexpr MsgType kType = MsgType::kPing;
  static constexpr std::size_t kPayloadSize = 4;
  std::uint32_t nonce = 0;
};

struct Status {
  static constexpr MsgType kType = MsgType::kStatus;
  static constexpr std::size_t kPayloadSize = 36;
  std::uint32_t mcu_time_us = 0;
  std::array<float, 4> w_radps{};  // measured, eq. 12 order
  std::array<float, 3> force_n{};  // handle force fx, fy, fz
  std::uint16_t flags = 0;         // kStatusFlag*
  std::uint16_t rx_errors = 0;     // frames the MCU could not use (wrapping counter)
};

struct Pong {
  static constexpr MsgType kType = MsgType::kPong;
  static constexpr std::size_t kPayloadSize = 8;
  std::uint32_t nonce = 0;
  std::uint32_t mcu_time_us = 0;
};

/// Header (type, seq) and trailer (crc) around the payload.
inline constexpr std::size_t kFrameOverhead = 4;
inline constexpr std::size_t kMaxPayloadSize = Status::kPayloadSize;
inline constexpr std::size_t kMaxRawFrameSize = kFrameOverhead + kMaxPayloadSize;
/// Largest frame on the wire: COBS of the raw frame plus the 0x00 delimiter.
inline constexpr std::size_t kMaxWireFrameSize = cobs_max_encoded_size(kMaxRawFrameSize) + 1;

/// Payload (de)serialisation, little-endian, floats as IEEE-754 binary32.
void encode_payload(const WheelCmd& m, std::span<std::uint8_t, WheelCmd::kPayloadSize> out);
void encode_payload(const Ping& m, std::span<std::uint8_t, Ping::kPayloadSize> out);
void encode_payload(const Status& m, std::span<std::uint8_t, Status::kPayloadSize> out);
void encode_payload(const Pong& m, std::span<std::uint8_t, Pong::kPayloadSize> out);
WheelCmd decode_wheel_cmd(std::span<const std::uint8_t, WheelCmd::kPayloadSize> in);
Ping decode_ping(std::span<const std::uint8_t, Ping::kPayloadSize> in);
Status decode_status(std::span<const std::uint8_t, Status::kPayloadSize> in);
Pong decode_pong(std::span<const std::uint8_t, Pong::kPayloadSize> in);

/// Encodes a whole wire frame (COBS block and the 0x00 delimiter) into `out`. Returns the
/// number of bytes written, or 0 when `out` is smaller than needed (kMaxWireFrameSize is
/// always enough).
std::size_t encode_frame(const WheelCmd& m, std::uint8_t seq, std::span<std::uint8_t> out);
std::size_t encode_frame(const Ping& m, std::uint8_t seq, std::span<std::uint8_t> out);
std::size_t encode_frame(const Status& m, std::uint8_t seq, std::span<std::uint8_t> out);
std::size_t encode_frame(const Pong& m, std::uint8_t seq, std::span<std::uint8_t> out);

/// One decoded message: `type` says which member is meaningful.
struct Message {
  MsgType type = MsgType::kPing;
  std::uint8_t seq = 0;
  WheelCmd wheel_cmd;
  Ping ping;
  Status status;
  Pong pong;
};

/// Why a frame was dropped.
enum class DecodeError : std::uint8_t {
  kNone = 0,
  kCobs,      // malformed COBS block
  kOversize,  // longer than the largest frame
  kTooShort,  // fewer bytes than type, seq and crc
  kBadCrc,
  kUnknownType,
  kWrongLength,  // payload length does not match the type
};
const char* to_string(DecodeError e);

/// Decodes one COBS block (between delimiters, without them) into `out`.
DecodeError decode_frame(std::span<const std::uint8_t> cobs_block, Message& out);

// --- Streaming decoder ---------------------------------------------------------------------

struct DecoderStats {
  std::uint32_t frames_ok = 0;
  std::uint32_t dropped_cobs = 0;
  std::uint32_t dropped_oversize = 0;
  std::uint32_t dropped_too_short = 0;
  std::uint32_t dropped_bad_crc = 0;
  std::uint32_t dropped_unknown_type = 0;
  std::uint32_t dropped_wrong_length = 0;
  std::uint32_t lost_frames = 0;  // seq gaps between good frames (not drops)
  std::uint32_t dropped_total() const {
    return dropped_cobs + dropped_oversize + dropped_too_short + dropped_bad_crc +
           dropped_unknown_type + dropped_wrong_length;
  }
};

/// Splits a byte stream on 0x00, decodes each block, counts what it drops and the gaps in
/// the sender's seq (wrapping at 255). Takes arbitrary chunks; no heap.
class StreamDecoder {
 public:
  /// Feeds bytes; calls `on_message(const Message&)` for each good frame, in order.
  template <typename OnMessage>
  void feed(std::span<const std::uint8_t> bytes, OnMessage&& on_message) {
    for (const std::uint8_t b : bytes) {
      if (b != 0) {
        if (size_ < buffer_.size()) {
          buffer_[size_++] = b;
        } else {
          overflow_ = true;  // keep discarding until the delimiter
        }
        continue;
      }
      if (finish_block()) on_message(static_cast<const Message&>(message_));
    }
  }

  const DecoderStats& stats() const { return stats_; }
  /// Forgets the last seq seen (after a reconnect, the sender may have restarted).
  void reset_sequence() { has_seq_ = false; }
  /// Drops any partial block and forgets the last seq.
  void reset() {
    size_ = 0;
    overflow_ = false;
    has_seq_ = false;
  }

 private:
  // Decodes the buffered block at a delimiter; true when message_ holds a good frame.
  bool finish_block();

  // One byte more than the largest block, so an oversize block is detected as such.
  std::array<std::uint8_t, kMaxWireFrameSize> buffer_{};
  std::size_t size_ = 0;
  bool overflow_ = false;
  bool has_seq_ = false;
  std::uint8_t last_seq_ = 0;
  Message message_{};
  DecoderStats stats_{};
};

}  // namespace canefollow::protocol
