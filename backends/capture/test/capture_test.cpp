// The pure parts of capture: MJPEG to grey, the mailbox, frame accounting, the source the
// loop reads. No device is needed (the V4L2 layer is only compiled here).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <thread>

#include "canefollow/capture/capture_source.hpp"
#include "canefollow/capture/frame_accounting.hpp"
#include "canefollow/capture/frame_mailbox.hpp"
#include "canefollow/capture/mjpeg.hpp"
#include "canefollow/capture/v4l2_capture.hpp"

namespace canefollow::capture {
namespace {

/// A colour test picture with texture, as a colour camera's MJPEG would carry.
cv::Mat colour_picture(int w = 640, int h = 480) {
  cv::Mat bgr(h, w, CV_8UC3);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> u(0, 255);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      bgr.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<uchar>((x * 3 + u(rng) / 8) & 0xFF),
                    static_cast<uchar>((y * 2) & 0xFF), static_cast<uchar>(((x + y) / 2) & 0xFF));
  cv::rectangle(bgr, {100, 100, 120, 120}, {0, 0, 0}, cv::FILLED);
  cv::rectangle(bgr, {130, 130, 60, 60}, {255, 255, 255}, cv::FILLED);
  return bgr;
}

std::vector<std::uint8_t> jpeg_of(const cv::Mat& img, int quality = 90) {
  std::vector<std::uint8_t> out;
  cv::imencode(".jpg", img, out, {cv::IMWRITE_JPEG_QUALITY, quality});
  return out;
}

TEST(Mjpeg, DecodesStraightToGreyExactlyAsImdecodeGreyscale) {
  const auto jpeg = jpeg_of(colour_picture());
  const cv::Mat grey = decode_mjpeg_grey(jpeg, {640, 480});
  ASSERT_FALSE(grey.empty());
  EXPECT_EQ(grey.type(), CV_8UC1);  // never colour
  const cv::Mat reference = cv::imdecode(jpeg, cv::IMREAD_GRAYSCALE);
  EXPECT_EQ(cv::norm(grey, reference, cv::NORM_INF), 0.0);
  // Decoding to colour and converting (what `run` did) is a different, costlier image:
  // libjpeg's grayscale output is the JPEG's luma plane, without the chroma upsampling and
  // the round trip through BGR. Measured on this picture: mean |difference| 0.05 grey levels,
  // up to 26 at sharp colour edges (chroma upsampled across them).
  cv::Mat via_colour;
  cv::cvtColor(cv::imdecode(jpeg, cv::IMREAD_COLOR), via_colour, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::norm(grey, via_colour, cv::NORM_INF), 0.0);
  EXPECT_LT(cv::norm(grey, via_colour, cv::NORM_L1) / static_cast<double>(grey.total()), 0.5);
}

TEST(Mjpeg, RefusesWhatIsNotAJpegOrHasAnotherSize) {
  const auto jpeg = jpeg_of(colour_picture(320, 240));
  EXPECT_TRUE(decode_mjpeg_grey(jpeg, {640, 480}).empty());
  EXPECT_FALSE(decode_mjpeg_grey(jpeg, {320, 240}).empty());
  EXPECT_FALSE(decode_mjpeg_grey(jpeg).empty());
  const std::vector<std::uint8_t> garbage(1000, 0x55);
  EXPECT_TRUE(decode_mjpeg_grey(garbage).empty());
  EXPECT_TRUE(decode_mjpeg_grey({}).empty());
  std::vector<std::uint8_t> header_only(jpeg.begin(), jpeg.begin() + 20);
  EXPECT_TRUE(decode_mjpeg_grey(header_only).empty());
}

TEST(Mjpeg, EncodesGreyAndRefusesColourOrABadQuality) {
  cv::Mat grey;
  cv::cvtColor(colour_picture(), grey, cv::COLOR_BGR2GRAY);
  const auto jpeg = encode_jpeg_grey(grey, 95);
  const cv::Mat back = decode_mjpeg_grey(jpeg, grey.size());
  ASSERT_FALSE(back.empty());
  // Quality 95 on this picture: mean absolute error about 1 grey level (measured 0.9).
  EXPECT_LT(cv::mean(cv::abs(cv::Mat_<float>(back) - cv::Mat_<float>(grey)))[0], 2.0);
  EXPECT_THROW(encode_jpeg_grey(colour_picture(), 95), std::invalid_argument);
  EXPECT_THROW(encode_jpeg_grey(grey, 0), std::invalid_argument);
  EXPECT_THROW(encode_jpeg_grey(grey, 101), std::invalid_argument);
}

CapturedFrame frame_at(double t_s, std::uint32_t seq, int value = 0) {
  CapturedFrame f;
  f.grey = cv::Mat(4, 4, CV_8UC1, cv::Scalar(value));
  f.t_capture_s = t_s;
  f.t_arrival_s = t_s + 0.01;
  f.sequence = seq;
  return f;
}

TEST(FrameMailbox, HandsOverTheNewestFrameAndCountsTheOverwritten) {
  FrameMailbox box;
  CapturedFrame out;
  EXPECT_FALSE(box.take(out));  // nothing yet: returns at once
  for (std::uint32_t i = 0; i < 3; ++i) box.post(frame_at(0.1 * i, i, static_cast<int>(i)));
  ASSERT_TRUE(box.take(out));
  EXPECT_EQ(out.sequence, 2u);
  EXPECT_DOUBLE_EQ(out.t_capture_s, 0.2);
  EXPECT_EQ(out.grey.at<uchar>(0, 0), 2);
  EXPECT_EQ(out.mailbox_seq, 3u);
  EXPECT_FALSE(box.take(out));  // taken: not handed over twice
  const MailboxCounts c = box.counts();
  EXPECT_EQ(c.posted, 3u);
  EXPECT_EQ(c.taken, 1u);
  EXPECT_EQ(c.overwritten, 2u);
  EXPECT_FALSE(box.drained());
  box.close();
  EXPECT_TRUE(box.drained());
}

TEST(FrameMailbox, AConsumerNeverSeesAnOlderFrameAndEveryPostIsAccountedFor) {
  // A producer posting as fast as it can against a consumer taking as fast as it can: what
  // the consumer gets is strictly newer each time, and posted = taken + overwritten (+1 left).
  FrameMailbox box;
  constexpr std::uint32_t kPosts = 20000;
  std::thread producer([&box] {
    for (std::uint32_t i = 1; i <= kPosts; ++i) box.post(frame_at(i * 1e-3, i));
    box.close();
  });
  std::uint32_t last = 0;
  std::uint64_t taken = 0;
  CapturedFrame out;
  while (!box.drained()) {
    if (box.take(out)) {
      ASSERT_GT(out.sequence, last);
      last = out.sequence;
      ++taken;
    }
  }
  producer.join();
  const MailboxCounts c = box.counts();
  EXPECT_EQ(c.posted, kPosts);
  EXPECT_EQ(c.taken, taken);
  EXPECT_EQ(c.posted, c.taken + c.overwritten);
  EXPECT_EQ(last, kPosts);  // the newest frame is always handed over in the end
}

TEST(FrameAccounting, SequenceGapsAreDrops) {
  FrameAccounting acc(1.0 / 120.0);
  const double p = 1.0 / 120.0;
  // Sequence 0, 1, 2, 5, 6: frames 3 and 4 lost by the driver (their times too: 3 periods).
  const std::uint32_t seq[] = {0, 1, 2, 5, 6};
  const double t[] = {0, p, 2 * p, 5 * p, 6 * p};
  for (int i = 0; i < 5; ++i) acc.observe(seq[i], t[i]);
  const FrameStats s = acc.stats();
  EXPECT_EQ(s.frames, 5u);
  EXPECT_EQ(s.drops, 2u);
  EXPECT_EQ(s.gaps, 1u);  // the 3-period interval
  EXPECT_NEAR(s.max_interval_s, 3 * p, 1e-12);
  EXPECT_NEAR(s.rate_hz(), 4.0 / (6 * p), 1e-9);
}

TEST(FrameAccounting, TimestampGapsBeyondOneAndAHalfPeriodsAreCountedWithoutDrops) {
  // A period of 1/128 s and times on a 1/1024 s grid: every interval is exact in binary, so
  // 1.5 periods is exactly the threshold (not a gap).
  const double p = 1.0 / 128.0;
  FrameAccounting acc(p);
  double t = 0.0;
  std::uint32_t seq = 0;
  acc.observe(seq++, t);
  for (const double k : {1.0, 1.5, 1.625, 1.0, 2.0, 1.0}) {  // two above 1.5 periods
    t += k * p;
    acc.observe(seq++, t);
  }
  const FrameStats s = acc.stats();
  EXPECT_EQ(s.drops, 0u);  // the driver's sequence has no hole: the camera was late, not lossy
  EXPECT_EQ(s.gaps, 2u);
}

TEST(FrameAccounting, JitterIsTheRmsDeviationOfTheIntervals) {
  // Intervals alternating 8 ms and 9 ms: mean 8.5 ms, every deviation 0.5 ms, rms 0.5 ms.
  FrameAccounting acc(0.0085);
  double t = 1000.0;
  for (std::uint32_t i = 0; i <= 100; ++i) {
    acc.observe(i, t);
    t += (i % 2 == 0) ? 0.008 : 0.009;
  }
  const FrameStats s = acc.stats();
  EXPECT_NEAR(s.mean_interval_s, 0.0085, 1e-9);
  EXPECT_NEAR(s.jitter_rms_s, 0.0005, 1e-9);
  EXPECT_EQ(s.gaps, 0u);
}

TEST(FrameAccounting, AWrappingSequenceIsNoDropAndABackwardTimeIsRefused) {
  FrameAccounting acc(0.01);
  acc.observe(0xFFFFFFFEu, 1.00);
  acc.observe(0xFFFFFFFFu, 1.01);
  acc.observe(0u, 1.02);
  acc.observe(1u, 1.015);  // earlier than the previous frame: no interval, counted
  const FrameStats s = acc.stats();
  EXPECT_EQ(s.drops, 0u);
  EXPECT_EQ(s.backwards, 1u);
  EXPECT_EQ(s.gaps, 0u);
  EXPECT_DOUBLE_EQ(s.last_t_s, 1.02);
}

TEST(CaptureSource, TheLoopGetsTheNewestFramePerCameraWithItsCaptureTime) {
  CaptureSource source(3, 1.0 / 120.0, /*end_when_drained=*/false);
  source.deliver(0, frame_at(1.000, 10, 1));
  source.deliver(0, frame_at(1.008, 11, 2));
  source.deliver(2, frame_at(1.004, 7, 3));
  std::vector<CameraFrame> frames;
  ASSERT_TRUE(source.read(1.01, frames));
  ASSERT_EQ(frames.size(), 2u);  // camera 1 has none
  EXPECT_EQ(frames[0].camera, 0);
  EXPECT_DOUBLE_EQ(frames[0].t_capture_s, 1.008);
  EXPECT_TRUE(frames[0].has_image);
  EXPECT_EQ(frames[0].image.at<uchar>(0, 0), 2);
  EXPECT_EQ(frames[1].camera, 2);
  ASSERT_TRUE(source.read(1.02, frames));
  EXPECT_TRUE(frames.empty());  // nothing new
  const CameraCaptureStats s0 = source.stats(0);
  EXPECT_EQ(s0.frames.frames, 2u);
  EXPECT_EQ(s0.mailbox.overwritten, 1u);
  EXPECT_EQ(s0.mailbox.taken, 1u);
  // Devices: a camera that has ended still leaves the source running (health events).
  for (int c = 0; c < 3; ++c) source.end(c, "gone");
  EXPECT_TRUE(source.read(1.03, frames));
  EXPECT_EQ(source.stats(1).end_reason, "gone");
}

// A frozen driver or camera hands back the very pixels of its previous frame, with its old
// capture time or with fresh ones: counted as repeated, not handed to the loop (the camera has
// no new frame for the health monitor). One pixel of difference (a live sensor's noise) makes
// a new frame.
TEST(CaptureSource, AFrameWithThePreviousFramesPixelsIsCountedAsRepeatedNotHandedOn) {
  CaptureSource source(1, 0.01, /*end_when_drained=*/false);
  source.deliver(0, frame_at(1.00, 1, 7));
  std::vector<CameraFrame> frames;
  ASSERT_TRUE(source.read(1.0, frames));
  EXPECT_EQ(frames.size(), 1u);
  source.deliver(0, frame_at(1.01, 2, 7));  // fresh time, the same pixels
  source.deliver(0, frame_at(1.00, 1, 7));  // the same buffer again
  ASSERT_TRUE(source.read(1.02, frames));
  EXPECT_TRUE(frames.empty());
  CapturedFrame live = frame_at(1.03, 4, 7);
  live.grey.at<uchar>(3, 3) = 8;
  source.deliver(0, std::move(live));
  ASSERT_TRUE(source.read(1.03, frames));
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_DOUBLE_EQ(frames[0].t_capture_s, 1.03);
  const CameraCaptureStats s = source.stats(0);
  EXPECT_EQ(s.repeated, 2u);
  EXPECT_EQ(s.mailbox.posted, 2u);
  EXPECT_EQ(s.frames.frames, 4u);  // the driver's accounting still sees every frame
}

TEST(CaptureSource, ARecordingEndsTheSourceOnceEveryChannelIsDrained) {
  CaptureSource source(2, 0.01, /*end_when_drained=*/true);
  source.deliver(1, frame_at(2.0, 0));
  source.end(0, "");
  source.end(1, "");
  std::vector<CameraFrame> frames;
  EXPECT_TRUE(source.read(2.0, frames));  // the last frame is still handed over
  EXPECT_EQ(frames.size(), 1u);
  EXPECT_FALSE(source.read(2.01, frames));
}

TEST(CaptureSource, ProducerThreadsAreStoppedAndJoined) {
  std::atomic<int> stopped{0};
  {
    CaptureSource source(1, 0.01, false);
    source.start([&](std::stop_token stop) {
      while (!stop.stop_requested()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      ++stopped;
    });
  }
  EXPECT_EQ(stopped.load(), 1);
}

TEST(V4l2Capture, TheDriversMonotonicTimestampIsTheCaptureTimeOnTheLoopsClock) {
  V4l2Buffer b;
  b.t_ns = 5'000'000'123LL;  // 5.000000123 s of CLOCK_MONOTONIC
  b.monotonic = true;
  // The loop's clock started at monotonic 4 s: offset -4 s.
  EXPECT_NEAR(capture_time_s(b, -4.0, 1.5), 1.000000123, 1e-12);
  b.monotonic = false;  // another clock: the host's dequeue time instead
  EXPECT_DOUBLE_EQ(capture_time_s(b, -4.0, 1.5), 1.5);
}

TEST(V4l2Device, AMissingDeviceIsRefusedNamingIt) {
  try {
    V4l2Settings s;
    s.device = "/nonexistent/video-canefollow";
    V4l2Device d(s);
    FAIL() << "opened";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "/nonexistent/video-canefollow: cannot open: No such file or directory");
  }
  EXPECT_TRUE(v4l2_devices_by_id("/nonexistent/by-id").empty());
  EXPECT_THROW(v4l2_formats("/dev/null"), std::runtime_error);  // not a V4L2 device
}

}  // namespace
}  // namespace canefollow::capture
