#pragma once
// The cameras as the following loop sees them (backends/seam CameraSource), fed by producer
// threads: one per V4L2 device (v4l2_capture.hpp), or one player of a recording
// (recording_player.hpp). Each camera has a channel: its frame accounting (drops, gaps, rate,
// jitter) and its mailbox (the newest frame). read() takes the newest frame of every camera
// that has a new one and never waits for a producer.
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "canefollow/backends/seam.hpp"
#include "canefollow/capture/frame_accounting.hpp"
#include "canefollow/capture/frame_mailbox.hpp"

namespace canefollow::capture {

class FrameRecorder;

/// One camera's capture so far.
struct CameraCaptureStats {
  FrameStats frames;      // as delivered by the producer (driver sequence and times)
  MailboxCounts mailbox;  // posted, taken by the loop, overwritten before taken
  std::uint64_t decode_failures = 0;
  std::uint64_t host_timestamps = 0;  // frames stamped by the host (no usable driver time)
  // Frames with the very pixels of the camera's previous frame (a frozen driver or camera
  // repeating its image, whatever its timestamps): counted, not handed to the loop. A live
  // sensor's noise never repeats a frame exactly.
  std::uint64_t repeated = 0;
  bool ended = false;      // the producer has stopped (device gone, played out)
  std::string end_reason;  // why, when it ended by a failure
};

class CaptureSource final : public CameraSource {
 public:
  /// `cameras` channels; `period_s` the nominal frame period (the gap threshold);
  /// `end_when_drained`: read() returns false once every channel has ended and been emptied (a
  /// recording); otherwise it keeps returning true (a device that is gone is a camera without
  /// frames, for the camera health monitor).
  CaptureSource(int cameras, double period_s, bool end_when_drained);
  ~CaptureSource() override;  // stops and joins the producer threads
  CaptureSource(const CaptureSource&) = delete;
  CaptureSource& operator=(const CaptureSource&) = delete;

  // --- producer side (thread-safe; one producer per camera) ---
  /// Counts the frame and posts it to the camera's mailbox. `jpeg`: its compressed bytes, given
  /// to the recorder when one is set.
  void deliver(int camera, CapturedFrame frame, std::span<const std::uint8_t> jpeg = {},
               std::uint16_t record_flags = 0);
  void count_decode_failure(int camera);
  void count_host_timestamp(int camera);
  /// The camera's producer has stopped; `reason` empty for a normal end.
  void end(int camera, const std::string& reason);
  /// Runs `body` on a thread owned by the source, stopped (stop_token) and joined by stop() or
  /// the destructor.
  void start(std::function<void(std::stop_token)> body);
  /// Frames delivered afterwards are also written to `recorder` (not owned; null: none).
  /// Call before start().
  void set_recorder(FrameRecorder* recorder) { recorder_ = recorder; }

  // --- loop side ---
  bool read(double t_s, std::vector<CameraFrame>& frames) override;
  /// Stops and joins the producers (idempotent).
  void stop();

  int cameras() const { return static_cast<int>(channels_.size()); }
  CameraCaptureStats stats(int camera) const;

 private:
  struct Channel {
    explicit Channel(double period_s) : accounting(period_s) {}
    FrameMailbox mailbox;
    mutable std::mutex mutex;  // guards the fields below
    FrameAccounting accounting;
    std::uint64_t decode_failures = 0;
    std::uint64_t host_timestamps = 0;
    std::uint64_t repeated = 0;
    cv::Mat last_grey;  // the previous frame's image (read only: posted images are never written)
    bool ended = false;
    std::string end_reason;
  };
  std::vector<std::unique_ptr<Channel>> channels_;
  bool end_when_drained_;
  FrameRecorder* recorder_ = nullptr;
  CapturedFrame taken_;
  std::vector<std::jthread> threads_;  // last: stopped and joined before the channels go
};

/// Seconds of CLOCK_MONOTONIC (the clock of V4L2 buffer timestamps and of
/// std::chrono::steady_clock on Linux).
double monotonic_now_s();

}  // namespace canefollow::capture
