#include "canefollow/capture/frame_recording.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <system_error>

namespace canefollow::capture {

namespace {

void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_f64(std::uint8_t* p, double v) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(bits >> (8 * i));
}
std::uint16_t get_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
std::uint32_t get_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}
double get_f64(const std::uint8_t* p) {
  std::uint64_t bits = 0;
  for (int i = 0; i < 8; ++i) bits |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  double v = 0.0;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

std::string errno_text() {
  return std::error_code(errno, std::generic_category()).message();
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Writer

FrameRecordingWriter::FrameRecordingWriter(const std::filesystem::path& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr)
    throw std::runtime_error("cannot write " + path.string() + ": " + errno_text());
  std::uint8_t head[kRecordingHeaderBytes];
  std::memcpy(head, kRecordingMagic, 8);
  put_u32(head + 8, kRecordingVersion);
  put_u32(head + 12, kRecordingHeaderBytes);
  put(head, sizeof head);
}

FrameRecordingWriter::~FrameRecordingWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

void FrameRecordingWriter::put(const void* data, std::size_t n) {
  if (std::fwrite(data, 1, n, file_) != n)
    throw std::runtime_error("cannot write " + path_.string() + ": " + errno_text());
}

void FrameRecordingWriter::write(const FrameRecord& r) {
  if (file_ == nullptr) throw std::runtime_error("cannot write " + path_.string() + ": closed");
  if (r.camera < 0 || r.camera >= kMaxRecordedCameras)
    throw std::invalid_argument("frame record: camera " + std::to_string(r.camera) +
                                "; allowed: 0 to " + std::to_string(kMaxRecordedCameras - 1));
  if (r.jpeg.empty() || r.jpeg.size() > kMaxPayloadBytes)
    throw std::invalid_argument("frame record: " + std::to_string(r.jpeg.size()) +
                                " payload bytes; allowed: 1 to " +
                                std::to_string(kMaxPayloadBytes));
  if (!std::isfinite(r.t_capture_s) || !std::isfinite(r.t_arrival_s))
    throw std::invalid_argument("frame record: times must be finite");
  if (records_ > 0 && r.t_arrival_s < last_arrival_s_)
    throw std::invalid_argument("frame record: arrival times must not decrease");
  std::uint8_t head[kRecordHeadBytes];
  put_u32(head, kRecordMarker);
  put_u16(head + 4, static_cast<std::uint16_t>(r.camera));
  put_u16(head + 6, r.flags);
  put_u32(head + 8, r.sequence);
  put_u32(head + 12, static_cast<std::uint32_t>(r.jpeg.size()));
  put_f64(head + 16, r.t_capture_s);
  put_f64(head + 24, r.t_arrival_s);
  put(head, sizeof head);
  put(r.jpeg.data(), r.jpeg.size());
  last_arrival_s_ = r.t_arrival_s;
  ++records_;
}

void FrameRecordingWriter::close() {
  if (file_ == nullptr) return;
  std::FILE* f = file_;
  file_ = nullptr;
  const bool flushed = std::fflush(f) == 0;
  const int flush_errno = errno;
  if (std::fclose(f) != 0 || !flushed) {
    if (!flushed) errno = flush_errno;
    throw std::runtime_error("cannot write " + path_.string() + ": " + errno_text());
  }
}

// ---------------------------------------------------------------------------------------------
// Reader

FrameRecordingReader::FrameRecordingReader(const std::filesystem::path& path) : path_(path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw RecordingError(path.string() + ": is a directory, not a frame recording");
  file_ = std::fopen(path.c_str(), "rb");
  if (file_ == nullptr) throw RecordingError(path.string() + ": cannot open: " + errno_text());
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) fail(0, "cannot read its size: " + ec.message());
  size_ = size;
  std::uint8_t head[kRecordingHeaderBytes];
  if (size_ < kRecordingHeaderBytes || std::fread(head, 1, sizeof head, file_) != sizeof head)
    fail(0, "not a frame recording (shorter than its " + std::to_string(kRecordingHeaderBytes) +
                "-byte header)");
  if (std::memcmp(head, kRecordingMagic, 8) != 0)
    fail(0, "not a frame recording (no CFFRAMES magic)");
  const std::uint32_t version = get_u32(head + 8);
  if (version != kRecordingVersion)
    fail(8, "version " + std::to_string(version) + "; this program reads version " +
                std::to_string(kRecordingVersion));
  const std::uint32_t header_bytes = get_u32(head + 12);
  if (header_bytes != kRecordingHeaderBytes)
    fail(12, "header size " + std::to_string(header_bytes) + "; version 1 has " +
                 std::to_string(kRecordingHeaderBytes));
  offset_ = kRecordingHeaderBytes;
}

FrameRecordingReader::~FrameRecordingReader() {
  if (file_ != nullptr) std::fclose(file_);
}

void FrameRecordingReader::fail(std::uint64_t at, const std::string& what) const {
  throw RecordingError(path_.string() + ": offset " + std::to_string(at) + ": " + what);
}

bool FrameRecordingReader::next(FrameRecord& out, bool with_payload) {
  if (offset_ == size_) return false;
  const std::uint64_t at = offset_;
  if (size_ - offset_ < kRecordHeadBytes)
    fail(at, "record cut short (its header needs " + std::to_string(kRecordHeadBytes) + " bytes, " +
                 std::to_string(size_ - offset_) + " left)");
  std::uint8_t head[kRecordHeadBytes];
  if (std::fseek(file_, static_cast<long>(at), SEEK_SET) != 0 ||
      std::fread(head, 1, sizeof head, file_) != sizeof head)
    fail(at, "cannot read: " + errno_text());
  if (get_u32(head) != kRecordMarker) fail(at, "no record marker (FRM1): damaged");
  const std::uint16_t camera = get_u16(head + 4);
  if (camera >= kMaxRecordedCameras)
    fail(at + 4, "camera " + std::to_string(camera) + "; allowed: 0 to " +
                     std::to_string(kMaxRecordedCameras - 1));
  const std::uint32_t n = get_u32(head + 12);
  if (n == 0 || n > kMaxPayloadBytes)
    fail(at + 12, "payload of " + std::to_string(n) + " bytes; allowed: 1 to " +
                      std::to_string(kMaxPayloadBytes));
  const double t_capture_s = get_f64(head + 16);
  const double t_arrival_s = get_f64(head + 24);
  if (!std::isfinite(t_capture_s)) fail(at + 16, "capture time is not finite");
  if (!std::isfinite(t_arrival_s)) fail(at + 24, "arrival time is not finite");
  if (any_ && t_arrival_s < last_arrival_s_)
    fail(at + 24, "arrival time " + std::to_string(t_arrival_s) +
                      " s before the previous "
                      "record's " +
                      std::to_string(last_arrival_s_) + " s");
  const std::uint64_t payload_at = at + kRecordHeadBytes;
  if (size_ - payload_at < n)
    fail(at, "record cut short (payload of " + std::to_string(n) + " bytes, " +
                 std::to_string(size_ - payload_at) + " left)");
  out.camera = camera;
  out.flags = get_u16(head + 6);
  out.sequence = get_u32(head + 8);
  out.t_capture_s = t_capture_s;
  out.t_arrival_s = t_arrival_s;
  if (with_payload) {
    out.jpeg.resize(n);
    if (std::fread(out.jpeg.data(), 1, n, file_) != n) fail(payload_at, "cannot read payload");
  } else {
    out.jpeg.clear();
  }
  offset_ = payload_at + n;
  last_arrival_s_ = t_arrival_s;
  any_ = true;
  return true;
}

RecordingSummary scan_recording(const std::filesystem::path& path) {
  FrameRecordingReader reader(path);
  RecordingSummary s;
  FrameRecord r;
  while (reader.next(r, /*with_payload=*/false)) {
    if (s.records == 0) s.first_arrival_s = r.t_arrival_s;
    s.last_arrival_s = r.t_arrival_s;
    ++s.records;
    const auto c = static_cast<std::size_t>(r.camera);
    if (s.frames_per_camera.size() <= c) {
      s.frames_per_camera.resize(c + 1, 0);
      s.last_arrival_s_per_camera.resize(c + 1, 0.0);
    }
    ++s.frames_per_camera[c];
    s.last_arrival_s_per_camera[c] = r.t_arrival_s;
  }
  return s;
}

}  // namespace canefollow::capture
