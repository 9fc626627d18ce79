#pragma once
// A CDR serializer for ROS 2 messages: XCDR1 (plain CDR as ROS 2's Fast DDS and Cyclone DDS
// write it), little-endian, behind the 4-byte RTPS encapsulation header 00 01 00 00
// (CDR_LE, options 0). Each primitive is aligned to its own size (8 for float64 and int64),
// measured from the first byte after the encapsulation header, padding with zeros. A string
// is a uint32 length that counts its terminating NUL, the bytes, the NUL; a sequence is a
// uint32 element count, then the elements; a fixed-size array is its elements alone.
#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>
#include <vector>

namespace canefollow::mcap {

static_assert(std::endian::native == std::endian::little,
              "CdrWriter copies values as they are in memory: little-endian hosts only");

class CdrWriter {
 public:
  CdrWriter() { reset(); }
  /// Starts a new message: the buffer holds the encapsulation header alone (its capacity
  /// stays, so a reused writer does not allocate once it has grown).
  void reset();

  void boolean(bool v) { u8(v ? 1 : 0); }
  void u8(std::uint8_t v) { put<1>(&v); }
  void i32(std::int32_t v) { put<4>(&v); }
  void u32(std::uint32_t v) { put<4>(&v); }
  void u64(std::uint64_t v) { put<8>(&v); }
  void f32(float v) { put<4>(&v); }
  void f64(double v) { put<8>(&v); }
  void string(std::string_view s);
  /// A sequence's element count (the elements follow, written by the caller).
  void sequence_size(std::size_t n) { u32(static_cast<std::uint32_t>(n)); }
  /// float64[] (with `with_size`, a sequence) or float64[N] (without).
  void f64s(std::span<const double> v, bool with_size);

  std::span<const std::uint8_t> data() const { return {buf_.data(), size_}; }

 private:
  // N bytes of a value as they are in memory (little-endian hosts: cdr.cpp checks), after
  // the zeros that align it to N. Inline: this is most of the recorder's time.
  template <std::size_t N>
  void put(const void* v) {
    const std::size_t pad = (N - (size_ - 4) % N) % N;  // alignment origin: after the header
    reserve(size_ + pad + N);
    for (std::size_t i = 0; i < pad; ++i) buf_[size_++] = 0;
    std::memcpy(buf_.data() + size_, v, N);
    size_ += N;
  }
  // Room for `n` bytes in all (the buffer only grows, doubling).
  void reserve(std::size_t n) {
    if (n > buf_.size()) buf_.resize(std::max(n, 2 * buf_.size()));
  }

  std::vector<std::uint8_t> buf_;  // its first size_ bytes are the message
  std::size_t size_ = 0;
};

}  // namespace canefollow::mcap
