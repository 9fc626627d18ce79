#include "canefollow/protocol/protocol.hpp"

#include <bit>

namespace canefollow::protocol {

std::uint16_t crc16_ccitt_false(std::span<const std::uint8_t> data) {
  std::uint16_t crc = 0xFFFF;
  for (const std::uint8_t byte : data) {
    crc = static_cast<std::uint16_t>(crc ^ (static_cast<std::uint16_t>(byte) << 8));
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x8000u) != 0 ? static_cast<std::uint16_t>((crc << 1) ^ 0x1021u)
                                 : static_cast<std::uint16_t>(crc << 1);
    }
  }
  return crc;
}

std::size_t cobs_encode(std::span<const std::uint8_t> in, std::span<std::uint8_t> out) {
  if (out.size() < cobs_max_encoded_size(in.size())) return 0;
  std::size_t code_index = 0;  // where the current block's code byte goes
  std::size_t write = 1;
  std::uint8_t code = 1;
  for (const std::uint8_t byte : in) {
    if (byte == 0) {
      out[code_index] = code;
      code_index = write++;
      code = 1;
      continue;
    }
    out[write++] = byte;
    ++code;
    if (code == 0xFF) {  // a full block of 254 non-zero bytes, no implied zero
      out[code_index] = code;
      code_index = write++;
      code = 1;
    }
  }
  out[code_index] = code;
  return write;
}

CobsResult cobs_decode(std::span<const std::uint8_t> in, std::span<std::uint8_t> out) {
  std::size_t read = 0;
  std::size_t write = 0;
  while (read < in.size()) {
    const std::uint8_t code = in[read++];
    if (code == 0) return {0, false};
    const std::size_t run = static_cast<std::size_t>(code) - 1;
    if (read + run > in.size()) return {0, false};  // block runs past the end
    for (std::size_t i = 0; i < run; ++i) {
      const std::uint8_t byte = in[read++];
      if (byte == 0 || write >= out.size()) return {0, false};
      out[write++] = byte;
    }
    // A code below 0xFF implies a zero, except at the very end of the block.
    if (code != 0xFF && read < in.size()) {
      if (write >= out.size()) return {0, false};
      out[write++] = 0;
    }
  }
  return {write, true};
}

namespace {

void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v & 0xFFu);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFFu);
}
void put_f32(std::uint8_t* p, float v) {
  put_u32(p, std::bit_cast<std::uint32_t>(v));
}
std::uint16_t get_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (static_cast<std::uint16_t>(p[1]) << 8));
}
std::uint32_t get_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}
float get_f32(const std::uint8_t* p) {
  return std::bit_cast<float>(get_u32(p));
}

template <typename Msg>
std::size_t encode_frame_impl(const Msg& m, std::uint8_t seq, std::span<std::uint8_t> out) {
  std::array<std::uint8_t, kFrameOverhead + Msg::kPayloadSize> raw{};
  raw[0] = static_cast<std::uint8_t>(Msg::kType);
  raw[1] = seq;
  encode_payload(m, std::span<std::uint8_t, Msg::kPayloadSize>(raw.data() + 2, Msg::kPayloadSize));
  const std::uint16_t crc =
      crc16_ccitt_false(std::span<const std::uint8_t>(raw.data(), 2 + Msg::kPayloadSize));
  put_u16(raw.data() + 2 + Msg::kPayloadSize, crc);
  if (out.empty()) return 0;
  const std::size_t n = cobs_encode(raw, out.first(out.size() - 1));
  if (n == 0) return 0;
  out[n] = 0;
  return n + 1;
}

}  // namespace

void encode_payload(const WheelCmd& m, std::span<std::uint8_t, WheelCmd::kPayloadSize> out) {
  for (std::size_t i = 0; i < 4; ++i) put_f32(out.data() + 4 * i, m.w_radps[i]);
  put_u16(out.data() + 16, m.flags);
  put_u16(out.data() + 18, m.timeout_ms);
}
void encode_payload(const Ping& m, std::span<std::uint8_t, Ping::kPayloadSize> out) {
  put_u32(out.data(), m.nonce);
}
void encode_payload(const Status& m, std::span<std::uint8_t, Status::kPayloadSize> out) {
  put_u32(out.data(), m.mcu_time_us);
  for (std::size_t i = 0; i < 4; ++i) put_f32(out.data() + 4 + 4 * i, m.w_radps[i]);
  for (std::size_t i = 0; i < 3; ++i) put_f32(out.data() + 20 + 4 * i, m.force_n[i]);
  put_u16(out.data() + 32, m.flags);
  put_u16(out.data() + 34, m.rx_errors);
}
void encode_payload(const Pong& m, std::span<std::uint8_t, Pong::kPayloadSize> out) {
  put_u32(out.data(), m.nonce);
  put_u32(out.data() + 4, m.mcu_time_us);
}

WheelCmd decode_wheel_cmd(std::span<const std::uint8_t, WheelCmd::kPayloadSize> in) {
  WheelCmd m;
  for (std::size_t i = 0; i < 4; ++i) m.w_radps[i] = get_f32(in.data() + 4 * i);
  m.flags = get_u16(in.data() + 16);
  m.timeout_ms = get_u16(in.data() + 18);
  return m;
}
Ping decode_ping(std::span<const std::uint8_t, Ping::kPayloadSize> in) {
  return Ping{get_u32(in.data())};
}
Status decode_status(std::span<const std::uint8_t, Status::kPayloadSize> in) {
  Status m;
  m.mcu_time_us = get_u32(in.data());
  for (std::size_t i = 0; i < 4; ++i) m.w_radps[i] = get_f32(in.data() + 4 + 4 * i);
  for (std::size_t i = 0; i < 3; ++i) m.force_n[i] = get_f32(in.data() + 20 + 4 * i);
  m.flags = get_u16(in.data() + 32);
  m.rx_errors = get_u16(in.data() + 34);
  return m;
}
Pong decode_pong(std::span<const std::uint8_t, Pong::kPayloadSize> in) {
  return Pong{get_u32(in.data()), get_u32(in.data() + 4)};
}

std::size_t encode_frame(const WheelCmd& m, std::uint8_t seq, std::span<std::uint8_t> out) {
  return encode_frame_impl(m, seq, out);
}
std::size_t encode_frame(const Ping& m, std::uint8_t seq, std::span<std::uint8_t> out) {
  return encode_frame_impl(m, seq, out);
}
std::size_t encode_frame(const Status& m, std::uint8_t seq, std::span<std::uint8_t> out) {
  return encode_frame_impl(m, seq, out);
}
std::size_t encode_frame(const Pong& m, std::uint8_t seq, std::span<std::uint8_t> out) {
  return encode_frame_impl(m, seq, out);
}

const char* to_string(DecodeError e) {
  switch (e) {
    case DecodeError::kNone:
      return "none";
    case DecodeError::kCobs:
      return "cobs";
    case DecodeError::kOversize:
      return "oversize";
    case DecodeError::kTooShort:
      return "too short";
    case DecodeError::kBadCrc:
      return "bad crc";
    case DecodeError::kUnknownType:
      return "unknown type";
    case DecodeError::kWrongLength:
      return "wrong length";
  }
  return "?";
}

DecodeError decode_frame(std::span<const std::uint8_t> cobs_block, Message& out) {
  if (cobs_block.size() > cobs_max_encoded_size(kMaxRawFrameSize)) return DecodeError::kOversize;
  std::array<std::uint8_t, kMaxRawFrameSize> raw{};
  const CobsResult r = cobs_decode(cobs_block, raw);
  if (!r.ok) return DecodeError::kCobs;
  if (r.size < kFrameOverhead) return DecodeError::kTooShort;
  const std::size_t payload_size = r.size - kFrameOverhead;
  const std::uint16_t crc_wire = get_u16(raw.data() + r.size - 2);
  if (crc16_ccitt_false(std::span<const std::uint8_t>(raw.data(), r.size - 2)) != crc_wire) {
    return DecodeError::kBadCrc;
  }
  const std::uint8_t* payload = raw.data() + 2;
  const auto type = static_cast<MsgType>(raw[0]);
  switch (type) {
    case MsgType::kWheelCmd:
      if (payload_size != WheelCmd::kPayloadSize) return DecodeError::kWrongLength;
      out.wheel_cmd = decode_wheel_cmd(
          std::span<const std::uint8_t, WheelCmd::kPayloadSize>(payload, WheelCmd::kPayloadSize));
      break;
    case MsgType::kPing:
      if (payload_size != Ping::kPayloadSize) return DecodeError::kWrongLength;
      out.ping = decode_ping(
          std::span<const std::uint8_t, Ping::kPayloadSize>(payload, Ping::kPayloadSize));
      break;
    case MsgType::kStatus:
      if (payload_size != Status::kPayloadSize) return DecodeError::kWrongLength;
      out.status = decode_status(
          std::span<const std::uint8_t, Status::kPayloadSize>(payload, Status::kPayloadSize));
      break;
    case MsgType::kPong:
      if (payload_size != Pong::kPayloadSize) return DecodeError::kWrongLength;
      out.pong = decode_pong(
          std::span<const std::uint8_t, Pong::kPayloadSize>(payload, Pong::kPayloadSize));
      break;
    default:
      return DecodeError::kUnknownType;
  }
  out.type = type;
  out.seq = raw[1];
  return DecodeError::kNone;
}

bool StreamDecoder::finish_block() {
  const std::size_t size = size_;
  const bool overflow = overflow_;
  size_ = 0;
  overflow_ = false;
  if (size == 0 && !overflow) return false;  // empty block (repeated delimiter): not a frame
  DecodeError e = DecodeError::kOversize;
  if (!overflow) e = decode_frame(std::span<const std::uint8_t>(buffer_.data(), size), message_);
  switch (e) {
    case DecodeError::kNone:
      break;
    case DecodeError::kCobs:
      ++stats_.dropped_cobs;
      return false;
    case DecodeError::kOversize:
      ++stats_.dropped_oversize;
      return false;
    case DecodeError::kTooShort:
      ++stats_.dropped_too_short;
      return false;
    case DecodeError::kBadCrc:
      ++stats_.dropped_bad_crc;
      return false;
    case DecodeError::kUnknownType:
      ++stats_.dropped_unknown_type;
      return false;
    case DecodeError::kWrongLength:
      ++stats_.dropped_wrong_length;
      return false;
  }
  ++stats_.frames_ok;
  if (has_seq_) {
    // Frames between the last good one and this one never arrived (or were dropped above).
    stats_.lost_frames += static_cast<std::uint8_t>(message_.seq - last_seq_ - 1);
  }
  has_seq_ = true;
  last_seq_ = message_.seq;
  return true;
}

}  // namespace canefollow::protocol
