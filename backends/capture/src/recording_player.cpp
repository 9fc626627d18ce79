#include "canefollow/capture/recording_player.hpp"

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <memory>
#include <mutex>
#include <utility>

#include "canefollow/capture/capture_source.hpp"
#include "canefollow/capture/mjpeg.hpp"

namespace canefollow::capture {

RecordingPlayer::RecordingPlayer(const std::filesystem::path& path, double start_s, Sink sink,
                                 cv::Size expected)
    : reader_(path), start_s_(start_s), sink_(std::move(sink)), expected_(expected) {
  // The first record is read here, so that a file that cannot be played is refused at once.
  reader_done_ = !reader_.next(record_);
  if (reader_done_) return;
  t0_s_ = record_.t_arrival_s;
  push(record_);
}

void RecordingPlayer::push(const FrameRecord& r) {
  Ahead a;
  a.camera = r.camera;
  a.due_s = start_s_ + (r.t_arrival_s - t0_s_);
  a.frame.grey = decode_mjpeg_grey(r.jpeg, expected_);
  a.frame.t_capture_s = start_s_ + (r.t_capture_s - t0_s_);
  a.frame.t_arrival_s = a.due_s;
  a.frame.sequence = r.sequence;
  a.jpeg = r.jpeg;
  a.flags = r.flags;
  ahead_.push_back(std::move(a));
}

void RecordingPlayer::read_ahead(double horizon_s) {
  while (!reader_done_ && error_.empty() && (ahead_.empty() || ahead_.back().due_s <= horizon_s)) {
    try {
      reader_done_ = !reader_.next(record_);
    } catch (const RecordingError& e) {
      error_ = e.what();
      return;
    }
    if (!reader_done_) push(record_);
  }
}

double RecordingPlayer::next_due_s() const {
  if (!ahead_.empty()) return ahead_.front().due_s;
  return error_.empty() ? std::numeric_limits<double>::infinity()
                        : -std::numeric_limits<double>::infinity();
}

void RecordingPlayer::end_cameras_that_stop(const RecordingSummary& summary, double before_end_s,
                                            EndSink on_end) {
  remaining_ = summary.frames_per_camera;
  stops_early_.assign(remaining_.size(), false);
  for (std::size_t c = 0; c < remaining_.size(); ++c) {
    stops_early_[c] = remaining_[c] > 0 &&
                      summary.last_arrival_s - summary.last_arrival_s_per_camera[c] > before_end_s;
  }
  on_end_ = std::move(on_end);
}

int RecordingPlayer::deliver_until(double now_s) {
  int n = 0;
  read_ahead(now_s);
  while (!ahead_.empty() && ahead_.front().due_s <= now_s) {
    Ahead a = std::move(ahead_.front());
    ahead_.pop_front();
    if (a.frame.grey.empty()) {
      ++decode_failures_;
    } else {
      sink_(a.camera, std::move(a.frame), a.jpeg, a.flags);
      ++delivered_;
      ++n;
    }
    const auto c = static_cast<std::size_t>(a.camera);
    if (c < remaining_.size() && remaining_[c] > 0 && --remaining_[c] == 0 && stops_early_[c] &&
        on_end_) {
      on_end_(a.camera, a.due_s);
    }
    read_ahead(now_s);
  }
  if (ahead_.empty() && !error_.empty()) {
    std::string e;
    e.swap(error_);  // reported once; the player is then done
    reader_done_ = true;
    throw RecordingError(e);
  }
  read_ahead(now_s + kDecodeAhead_s);  // decoded while waiting for their arrival
  return n;
}

std::string play_recording(RecordingPlayer& player, PlaybackClock& clock, std::stop_token stop) {
  try {
    while (!player.done() && !stop.stop_requested()) {
      const double due_s = player.next_due_s();
      if (clock.now_s() < due_s) clock.sleep_until(due_s, stop);
      if (stop.stop_requested()) break;
      player.deliver_until(clock.now_s());
    }
  } catch (const RecordingError& e) {
    return e.what();
  }
  return {};
}

}  // namespace canefollow::capture

namespace canefollow::capture {

double MonotonicPlaybackClock::now_s() const {
  return monotonic_now_s() + offset_s_;
}

void MonotonicPlaybackClock::sleep_until(double t_s, std::stop_token stop) {
  std::mutex m;
  std::condition_variable_any cv;
  std::unique_lock lock(m);
  const double wait_s = t_s - now_s();
  if (!(wait_s > 0.0)) return;
  cv.wait_for(lock, stop, std::chrono::duration<double>(wait_s), [] { return false; });
}

void start_recording_playback(CaptureSource& source, const std::filesystem::path& path,
                              double start_s, const std::vector<cv::Size>& expected,
                              PlaybackClock& clock) {
  const RecordingSummary summary = scan_recording(path);  // damage is refused before the start
  auto player = std::make_shared<RecordingPlayer>(
      path, start_s,
      [&source, expected](int camera, CapturedFrame f, std::span<const std::uint8_t> jpeg,
                          std::uint16_t flags) {
        const auto c = static_cast<std::size_t>(camera);
        if (c < expected.size() && !expected[c].empty() && f.grey.size() != expected[c]) {
          source.count_decode_failure(camera);
          return;
        }
        source.deliver(camera, std::move(f), jpeg, flags);
      });
  player->end_cameras_that_stop(
      summary, kCameraStopsBeforeEnd_s, [&source](int camera, double t_s) {
        char reason[96];
        std::snprintf(reason, sizeof reason, "the recording has no frames of it after t = %.2f s",
                      t_s);
        source.end(camera, reason);
      });
  source.start([&source, &clock, player](std::stop_token stop) {
    const std::string error = play_recording(*player, clock, stop);
    for (int c = 0; c < source.cameras(); ++c) source.end(c, error);
  });
}

}  // namespace canefollow::capture
