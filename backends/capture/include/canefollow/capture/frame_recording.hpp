#pragma once
// Recorded camera frames: each frame's MJPEG bytes with its camera, the driver's sequence
// number and its capture and arrival times, in a file of length-prefixed records after a
// versioned header (docs/capture.md, "The recording format"). The writer and the reader are
// exact: bytes and times (IEEE 754 doubles) round-trip bit for bit. The reader refuses a
// damaged file with a RecordingError naming the file and the byte offset; it never reads
// past a record's declared size, and a record larger than kMaxPayloadBytes is refused.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace canefollow::capture {

inline constexpr char kRecordingMagic[8] = {'C', 'F', 'F', 'R', 'A', 'M', 'E', 'S'};
inline constexpr std::uint32_t kRecordingVersion = 1;
inline constexpr std::uint32_t kRecordingHeaderBytes = 16;  // magic, version, header size
inline constexpr std::uint32_t kRecordMarker = 0x314D5246;  // "FRM1" little-endian
inline constexpr std::uint32_t kRecordHeadBytes = 32;
// The largest JPEG a record may hold: a 640x480 MJPEG frame is 20-120 kB; 8 MiB holds a
// 4K frame at any quality and keeps a damaged size field from allocating gigabytes.
inline constexpr std::uint32_t kMaxPayloadBytes = 8u << 20;
inline constexpr int kMaxRecordedCameras = 16;
// Record flag: the capture time is the host's clock at dequeue (the driver gave none usable).
inline constexpr std::uint16_t kFlagHostTimestamp = 1;

struct FrameRecord {
  int camera = 0;
  std::uint16_t flags = 0;
  std::uint32_t sequence = 0;
  double t_capture_s = 0.0;  // on the recording's clock
  double t_arrival_s = 0.0;  // ... when the frame reached the loop's side
  std::vector<std::uint8_t> jpeg;
};

/// A file that is not a recording, is damaged or cut short: "FILE: offset N: what".
class RecordingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class FrameRecordingWriter {
 public:
  /// Creates (truncates) the file and writes the header; throws std::runtime_error naming
  /// the path and the system's reason when it cannot.
  explicit FrameRecordingWriter(const std::filesystem::path& path);
  ~FrameRecordingWriter();
  FrameRecordingWriter(const FrameRecordingWriter&) = delete;
  FrameRecordingWriter& operator=(const FrameRecordingWriter&) = delete;

  /// Appends one record. Throws std::invalid_argument for a record the reader would refuse
  /// (camera outside 0-15, empty or oversized payload, a time that is not finite, an arrival
  /// earlier than the previous record's) and std::runtime_error when the write fails.
  void write(const FrameRecord& record);
  /// Flushes and closes; throws std::runtime_error if that fails. The destructor closes
  /// without throwing.
  void close();
  std::uint64_t records() const { return records_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  void put(const void* data, std::size_t n);
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  std::uint64_t records_ = 0;
  double last_arrival_s_ = 0.0;
};

class FrameRecordingReader {
 public:
  /// Opens the file and checks its header; throws RecordingError when it cannot.
  explicit FrameRecordingReader(const std::filesystem::path& path);
  ~FrameRecordingReader();
  FrameRecordingReader(const FrameRecordingReader&) = delete;
  FrameRecordingReader& operator=(const FrameRecordingReader&) = delete;

  /// Reads the next record into `out`; false at the end of the file (after a whole record).
  /// Throws RecordingError for a damaged or cut-short record. `with_payload` false: the JPEG
  /// is skipped (out.jpeg left empty), its size still checked against the file.
  bool next(FrameRecord& out, bool with_payload = true);
  /// The byte offset of the next record.
  std::uint64_t offset() const { return offset_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  [[noreturn]] void fail(std::uint64_t at, const std::string& what) const;
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  std::uint64_t offset_ = 0;
  std::uint64_t size_ = 0;
  double last_arrival_s_ = 0.0;
  bool any_ = false;
};

/// What a whole recording holds (read to its end, payloads skipped but checked for size).
struct RecordingSummary {
  std::uint64_t records = 0;
  std::vector<std::uint64_t> frames_per_camera;   // index: camera
  std::vector<double> last_arrival_s_per_camera;  // index: camera; 0 for one without frames
  double first_arrival_s = 0.0;
  double last_arrival_s = 0.0;
};
/// Reads the whole file; throws RecordingError at its first damage.
RecordingSummary scan_recording(const std::filesystem::path& path);

}  // namespace canefollow::capture
