#pragma once
// A recording played back as if its cameras were live: each frame is handed to its camera's
// channel (the same path as a device's frames) when the player's clock reaches its recorded
// arrival time, both times shifted so that the recording's first arrival falls on the start
// instant. Frames are decoded ahead of their arrival (kDecodeAhead_s): a camera's own capture
// thread decodes while the others do, and one player decoding four cameras' frames of the
// same instant after it would hand the last of them on several ms late. The schedule
// (RecordingPlayer) is pure: it is driven by the times it is given; play_recording() drives it from
// a clock on a thread.
#include <deque>
#include <functional>
#include <limits>
#include <opencv2/core/types.hpp>
#include <span>
#include <stop_token>
#include <string>
#include <vector>

#include "canefollow/capture/frame_mailbox.hpp"
#include "canefollow/capture/frame_recording.hpp"

namespace canefollow::capture {

/// A camera whose recorded frames end this long before the recording's last frame was gone
/// before the recording ended (12 periods at 120 Hz; the cameras of a recording that is
/// simply played out end within a period or two of each other).
inline constexpr double kCameraStopsBeforeEnd_s = 0.1;
/// How far ahead of their arrival frames are read and decoded (a period and a fifth at 120 Hz).
inline constexpr double kDecodeAhead_s = 0.01;

class RecordingPlayer {
 public:
  /// Where a decoded frame goes: (camera, frame).
  /// Gets each frame with its recorded MJPEG bytes and flags (for a recorder: a played run
  /// records the same bytes again).
  using Sink =
      std::function<void(int, CapturedFrame, std::span<const std::uint8_t>, std::uint16_t)>;
  /// Opens the recording and reads its first record; throws RecordingError (naming the file and
  /// the offset) for a file it cannot play. `start_s`: the player clock's time of the
  /// recording's first arrival. `expected`: the frame size (empty: any); a frame of another
  /// size or that does not decode is counted in decode_failures() and not handed on.
  RecordingPlayer(const std::filesystem::path& path, double start_s, Sink sink,
                  cv::Size expected = {});

  /// The player clock's time of the next frame's arrival; +infinity when played out.
  /// -infinity when damage met while reading ahead is yet to be reported by deliver_until.
  double next_due_s() const;
  /// Hands on every frame due by `now_s`, in file order, then reads and decodes the frames due
  /// within kDecodeAhead_s after it; returns how many were handed on. Throws RecordingError
  /// for damage met on the way, once every frame before it has been handed on.
  int deliver_until(double now_s);
  bool done() const { return ahead_.empty() && reader_done_ && error_.empty(); }
  /// A camera that the recording holds no more frames of while the others go on (unplugged
  /// while recording, or cut out of it) ends like a device that is gone: `on_end(camera, t_s)`
  /// right after its last frame is handed on (t_s: that frame's arrival on the player clock),
  /// when its last frame arrives more than `before_end_s` before the recording's last.
  /// Cameras whose frames run to the end end with the playback. `summary`: the recording's.
  using EndSink = std::function<void(int, double)>;
  void end_cameras_that_stop(const RecordingSummary& summary, double before_end_s, EndSink on_end);
  std::uint64_t delivered() const { return delivered_; }
  std::uint64_t decode_failures() const { return decode_failures_; }

 private:
  struct Ahead {
    int camera = 0;
    double due_s = 0.0;
    CapturedFrame frame;  // grey empty: the frame did not decode
    std::vector<std::uint8_t> jpeg;
    std::uint16_t flags = 0;
  };
  /// Reads (and decodes) records until one is due after `horizon_s` or the file ends; damage
  /// is kept in error_ for deliver_until to throw in its turn.
  void read_ahead(double horizon_s);
  void push(const FrameRecord& r);
  FrameRecordingReader reader_;
  double start_s_;
  Sink sink_;
  cv::Size expected_;
  FrameRecord record_;  // the reader's buffer
  double t0_s_ = 0.0;   // the recording's first arrival
  std::deque<Ahead> ahead_;
  bool reader_done_ = false;
  std::string error_;  // damage met while reading ahead, not yet thrown
  std::uint64_t delivered_ = 0;
  std::uint64_t decode_failures_ = 0;
  std::vector<std::uint64_t> remaining_;  // per camera: frames not yet handed on (or failed)
  std::vector<bool> stops_early_;         // per camera: its frames end before the recording's
  EndSink on_end_;
};

/// The clock a player thread waits on.
class PlaybackClock {
 public:
  virtual ~PlaybackClock() = default;
  virtual double now_s() const = 0;
  /// Returns at `t_s` or when `stop` is requested, whichever comes first.
  virtual void sleep_until(double t_s, std::stop_token stop) = 0;
};

/// Plays `player` out on `clock`: sleeps until each frame's arrival, hands it on. Returns when
/// played out or stopped; a RecordingError met on the way is returned as its message (empty:
/// none).
std::string play_recording(RecordingPlayer& player, PlaybackClock& clock, std::stop_token stop);

}  // namespace canefollow::capture

namespace canefollow::capture {

class CaptureSource;

/// CLOCK_MONOTONIC shifted by `offset_s` (the loop clock's time minus monotonic_now_s()).
class MonotonicPlaybackClock final : public PlaybackClock {
 public:
  explicit MonotonicPlaybackClock(double offset_s) : offset_s_(offset_s) {}
  double now_s() const override;
  void sleep_until(double t_s, std::stop_token stop) override;

 private:
  double offset_s_;
};

/// Plays `path` into `source` on a thread of the source, the recording's first arrival at
/// `clock`'s `start_s`; every camera's channel ends when it is played out (with the error's
/// message when the file turns out damaged on the way). Checks the whole file first: throws
/// RecordingError (file and offset) for one it cannot play. `expected[c]`: camera c's frame
/// size (missing or empty: any); a frame of another size counts as a decode failure. Frames
/// of cameras the source lacks are skipped. `clock` must outlive the source's threads.
void start_recording_playback(CaptureSource& source, const std::filesystem::path& path,
                              double start_s, const std::vector<cv::Size>& expected,
                              PlaybackClock& clock);

}  // namespace canefollow::capture
