#include "canefollow/mcap/cdr.hpp"

#include <cstring>

namespace canefollow::mcap {

void CdrWriter::reset() {
  reserve(256);
  buf_[0] = 0x00;  // CDR_LE
  buf_[1] = 0x01;
  buf_[2] = 0x00;  // options
  buf_[3] = 0x00;
  size_ = 4;
}

void CdrWriter::string(std::string_view s) {
  u32(static_cast<std::uint32_t>(s.size() + 1));
  reserve(size_ + s.size() + 1);
  if (!s.empty()) std::memcpy(buf_.data() + size_, s.data(), s.size());
  size_ += s.size();
  buf_[size_++] = 0;  // the NUL the length counts
}

void CdrWriter::f64s(std::span<const double> v, bool with_size) {
  if (with_size) sequence_size(v.size());
  for (double x : v) f64(x);
}

}  // namespace canefollow::mcap
