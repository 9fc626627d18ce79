#include "canefollow/capture/capture_source.hpp"

#include <time.h>

#include <cstring>
#include <stdexcept>
#include <utility>

#include "canefollow/capture/frame_recorder.hpp"

namespace canefollow::capture {

namespace {

/// The same 8-bit image, pixel for pixel (a 640x480 frame: one 300 kB memcmp).
bool same_pixels(const cv::Mat& a, const cv::Mat& b) {
  if (a.empty() || b.empty() || a.size() != b.size() || a.type() != b.type()) return false;
  const std::size_t row_bytes = static_cast<std::size_t>(a.cols) * a.elemSize();
  for (int y = 0; y < a.rows; ++y) {
    if (std::memcmp(a.ptr(y), b.ptr(y), row_bytes) != 0) return false;
  }
  return true;
}

}  // namespace

CaptureSource::CaptureSource(int cameras, double period_s, bool end_when_drained)
    : end_when_drained_(end_when_drained) {
  if (cameras < 1 || cameras > 64)
    throw std::invalid_argument("CaptureSource: " + std::to_string(cameras) + " cameras");
  for (int i = 0; i < cameras; ++i) channels_.push_back(std::make_unique<Channel>(period_s));
}

CaptureSource::~CaptureSource() {
  stop();
}

void CaptureSource::stop() {
  for (auto& t : threads_) t.request_stop();
  for (auto& t : threads_) {
    if (t.joinable()) t.join();
  }
  threads_.clear();
}

void CaptureSource::start(std::function<void(std::stop_token)> body) {
  threads_.emplace_back(std::move(body));
}

void CaptureSource::deliver(int camera, CapturedFrame frame, std::span<const std::uint8_t> jpeg,
                            std::uint16_t record_flags) {
  if (camera < 0 || camera >= cameras()) return;  // a recorded camera the config lacks
  Channel& ch = *channels_[static_cast<std::size_t>(camera)];
  {
    std::lock_guard lock(ch.mutex);
    ch.accounting.observe(frame.sequence, frame.t_capture_s);
  }
  if (recorder_ != nullptr && !jpeg.empty()) {
    recorder_->push(camera, frame.sequence, frame.t_capture_s, frame.t_arrival_s, jpeg,
                    record_flags);
  }
  // Only this camera's producer touches last_grey; the count is read by stats().
  if (same_pixels(ch.last_grey, frame.grey)) {
    std::lock_guard lock(ch.mutex);
    ++ch.repeated;
    return;
  }
  ch.last_grey = frame.grey;
  ch.mailbox.post(std::move(frame));
}

void CaptureSource::count_decode_failure(int camera) {
  if (camera < 0 || camera >= cameras()) return;
  Channel& ch = *channels_[static_cast<std::size_t>(camera)];
  std::lock_guard lock(ch.mutex);
  ++ch.decode_failures;
}

void CaptureSource::count_host_timestamp(int camera) {
  if (camera < 0 || camera >= cameras()) return;
  Channel& ch = *channels_[static_cast<std::size_t>(camera)];
  std::lock_guard lock(ch.mutex);
  ++ch.host_timestamps;
}

void CaptureSource::end(int camera, const std::string& reason) {
  if (camera < 0 || camera >= cameras()) return;
  Channel& ch = *channels_[static_cast<std::size_t>(camera)];
  {
    std::lock_guard lock(ch.mutex);
    ch.ended = true;
    if (ch.end_reason.empty()) ch.end_reason = reason;
  }
  ch.mailbox.close();
}

bool CaptureSource::read(double /*t_s*/, std::vector<CameraFrame>& frames) {
  frames.clear();
  bool all_drained = true;
  for (std::size_t i = 0; i < channels_.size(); ++i) {
    Channel& ch = *channels_[i];
    if (ch.mailbox.take(taken_)) {
      CameraFrame f;
      f.camera = static_cast<int>(i);
      f.t_capture_s = taken_.t_capture_s;
      f.t_arrival_s = taken_.t_arrival_s;
      f.has_image = true;
      f.image = std::move(taken_.grey);
      frames.push_back(std::move(f));
      taken_.grey = cv::Mat();
    }
    all_drained = all_drained && ch.mailbox.drained();
  }
  return !(end_when_drained_ && all_drained && frames.empty());
}

CameraCaptureStats CaptureSource::stats(int camera) const {
  CameraCaptureStats s;
  if (camera < 0 || camera >= cameras()) return s;
  const Channel& ch = *channels_[static_cast<std::size_t>(camera)];
  s.mailbox = ch.mailbox.counts();
  std::lock_guard lock(ch.mutex);
  s.frames = ch.accounting.stats();
  s.decode_failures = ch.decode_failures;
  s.host_timestamps = ch.host_timestamps;
  s.repeated = ch.repeated;
  s.ended = ch.ended;
  s.end_reason = ch.end_reason;
  return s;
}

double monotonic_now_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace canefollow::capture
