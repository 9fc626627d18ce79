// Recordings of frames: the file format round-trips exactly, damage is refused with the file
// and the offset, the player hands frames on at their recorded times (on a fake clock).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <thread>

#include "canefollow/capture/capture_source.hpp"
#include "canefollow/capture/frame_recorder.hpp"
#include "canefollow/capture/frame_recording.hpp"
#include "canefollow/capture/mjpeg.hpp"
#include "canefollow/capture/recording_cameras.hpp"
#include "canefollow/capture/recording_player.hpp"

namespace canefollow::capture {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

fs::path tmp_file(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "canefollow_capture_test";
  fs::create_directories(dir);
  return dir / (name + "_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                ".cfframes");
}

std::vector<std::uint8_t> file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
void put_bytes(const fs::path& p, const std::vector<std::uint8_t>& b) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

std::vector<std::uint8_t> grey_jpeg(int value, int w = 64, int h = 48) {
  cv::Mat img(h, w, CV_8UC1, cv::Scalar(value));
  cv::rectangle(img, {8, 8, 16, 16}, cv::Scalar(255 - value), cv::FILLED);
  return encode_jpeg_grey(img, 90);
}

FrameRecord record(int camera, std::uint32_t seq, double tc, double ta,
                   std::vector<std::uint8_t> bytes) {
  FrameRecord r;
  r.camera = camera;
  r.sequence = seq;
  r.t_capture_s = tc;
  r.t_arrival_s = ta;
  r.jpeg = std::move(bytes);
  return r;
}

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

TEST(FrameRecording, WriterAndReaderRoundTripBytesAndTimesExactly) {
  const fs::path path = tmp_file("roundtrip");
  std::mt19937 rng(3);
  std::vector<FrameRecord> written;
  // Times no decimal text would keep: 0.1 + 0.2, a denormal, negative, the next double.
  const double times[] = {0.1 + 0.2, std::numeric_limits<double>::denorm_min(), -5.5,
                          std::nextafter(1.0, 2.0), 1e9 + 1.0 / 3.0};
  {
    FrameRecordingWriter w(path);
    double arrival = -10.0;
    for (int i = 0; i < 40; ++i) {
      std::vector<std::uint8_t> bytes(1 + rng() % 5000);
      for (auto& b : bytes) b = static_cast<std::uint8_t>(rng());
      arrival = std::nextafter(arrival, 1e300) + (i % 3 == 0 ? 0.0 : 0.004);
      FrameRecord r =
          record(i % 4, 1000u + static_cast<std::uint32_t>(i), times[i % 5], arrival, bytes);
      r.flags = static_cast<std::uint16_t>(i % 2);
      w.write(r);
      written.push_back(r);
    }
    w.close();
    EXPECT_EQ(w.records(), 40u);
  }
  FrameRecordingReader rd(path);
  FrameRecord r;
  for (const FrameRecord& want : written) {
    ASSERT_TRUE(rd.next(r));
    EXPECT_EQ(r.camera, want.camera);
    EXPECT_EQ(r.flags, want.flags);
    EXPECT_EQ(r.sequence, want.sequence);
    EXPECT_TRUE(same_bits(r.t_capture_s, want.t_capture_s));
    EXPECT_TRUE(same_bits(r.t_arrival_s, want.t_arrival_s));
    EXPECT_EQ(r.jpeg, want.jpeg);
  }
  EXPECT_FALSE(rd.next(r));
  EXPECT_EQ(rd.offset(), fs::file_size(path));
  const RecordingSummary s = scan_recording(path);
  EXPECT_EQ(s.records, 40u);
  EXPECT_EQ(s.frames_per_camera, (std::vector<std::uint64_t>{10, 10, 10, 10}));
}

TEST(FrameRecording, TheWriterRefusesRecordsTheReaderWouldRefuse) {
  FrameRecordingWriter w(tmp_file("refuse"));
  EXPECT_THROW(w.write(record(16, 0, 0, 0, {1})), std::invalid_argument);
  EXPECT_THROW(w.write(record(-1, 0, 0, 0, {1})), std::invalid_argument);
  EXPECT_THROW(w.write(record(0, 0, 0, 0, {})), std::invalid_argument);
  EXPECT_THROW(w.write(record(0, 0, std::nan(""), 0, {1})), std::invalid_argument);
  w.write(record(0, 0, 0, 1.0, {1}));
  EXPECT_THROW(w.write(record(0, 0, 0, 0.5, {1})), std::invalid_argument);  // arrival back
  EXPECT_THROW(FrameRecordingWriter("/nonexistent/dir/x.cfframes"), std::runtime_error);
}

/// A recording of three records of 10 payload bytes: records at offsets 16, 58, 100; 142 long.
fs::path three_records(const std::string& name) {
  const fs::path path = tmp_file(name);
  FrameRecordingWriter w(path);
  for (int i = 0; i < 3; ++i)
    w.write(record(0, static_cast<std::uint32_t>(i), i * 0.01, i * 0.01,
                   std::vector<std::uint8_t>(10, 0xAB)));
  w.close();
  return path;
}

std::string error_reading(const fs::path& path) {
  try {
    FrameRecordingReader rd(path);
    FrameRecord r;
    while (rd.next(r)) {
    }
  } catch (const RecordingError& e) {
    return e.what();
  }
  return "";
}

TEST(FrameRecording, ATruncatedFileNamesTheFileAndTheOffsetOfTheCutRecord) {
  const fs::path path = three_records("truncated");
  const auto bytes = file_bytes(path);
  ASSERT_EQ(bytes.size(), 16u + 3u * 42u);
  // Cut in the second record's payload (it starts at 58, its payload at 90).
  put_bytes(path, {bytes.begin(), bytes.begin() + 95});
  EXPECT_EQ(error_reading(path),
            path.string() + ": offset 58: record cut short (payload of 10 bytes, 5 left)");
  put_bytes(path, {bytes.begin(), bytes.begin() + 70});
  EXPECT_EQ(error_reading(path),
            path.string() + ": offset 58: record cut short (its header needs 32 bytes, 12 left)");
  put_bytes(path, {bytes.begin(), bytes.begin() + 5});
  EXPECT_EQ(error_reading(path), path.string() +
                                     ": offset 0: not a frame recording (shorter than its "
                                     "16-byte header)");
  // Every cut: either a clean end at a record boundary or a RecordingError, never more.
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    put_bytes(path, {bytes.begin(), bytes.begin() + static_cast<long>(n)});
    const bool boundary = n >= 16 && (n - 16) % 42 == 0;
    EXPECT_EQ(error_reading(path).empty(), boundary) << n;
  }
}

TEST(FrameRecording, CorruptFieldsAreRefusedNamingTheirOffset) {
  const fs::path path = three_records("corrupt");
  const auto good = file_bytes(path);
  auto with = [&](std::size_t at, std::vector<std::uint8_t> patch) {
    auto b = good;
    std::copy(patch.begin(), patch.end(), b.begin() + static_cast<long>(at));
    put_bytes(path, b);
    return error_reading(path);
  };
  const std::string p = path.string();
  EXPECT_EQ(with(0, {'X'}), p + ": offset 0: not a frame recording (no CFFRAMES magic)");
  EXPECT_EQ(with(8, {2}), p + ": offset 8: version 2; this program reads version 1");
  EXPECT_EQ(with(58, {0}), p + ": offset 58: no record marker (FRM1): damaged");
  EXPECT_EQ(with(58 + 4, {99}), p + ": offset 62: camera 99; allowed: 0 to 15");
  // A size field of 4 GiB is refused before anything is allocated.
  EXPECT_EQ(with(58 + 12, {0xFF, 0xFF, 0xFF, 0xFF}),
            p + ": offset 70: payload of 4294967295 bytes; allowed: 1 to 8388608");
  EXPECT_EQ(with(58 + 12, {0, 0, 0, 0}),
            p + ": offset 70: payload of 0 bytes; allowed: 1 to 8388608");
  EXPECT_EQ(with(58 + 16 + 6, {0xF8, 0x7F}), p + ": offset 74: capture time is not finite");
  EXPECT_THAT(with(100 + 24, {0, 0, 0, 0, 0, 0, 0, 0}),
              HasSubstr(": offset 124: arrival time 0.000000 s before the previous record's"));
  EXPECT_THAT(error_reading(tmp_file("missing_file")), HasSubstr(": cannot open: "));
  EXPECT_THROW(scan_recording(path), RecordingError);
}

TEST(FrameRecording, ArbitraryBytesNeverCrashTheReader) {
  // Random damage to a valid file: the reader ends or throws RecordingError, nothing else.
  const fs::path path = three_records("fuzz");
  const auto good = file_bytes(path);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 500; ++trial) {
    auto b = good;
    for (int k = 0; k < 3; ++k) b[rng() % b.size()] = static_cast<std::uint8_t>(rng());
    put_bytes(path, b);
    try {
      FrameRecordingReader rd(path);
      FrameRecord r;
      int n = 0;
      while (rd.next(r)) ASSERT_LE(++n, 3);
    } catch (const RecordingError&) {
    }
  }
}

/// A clock that jumps to the time it is asked to sleep until.
class FakeClock final : public PlaybackClock {
 public:
  double now_s() const override { return now_; }
  void sleep_until(double t_s, std::stop_token) override {
    if (t_s > now_) now_ = t_s;
  }
  double now_ = 0.0;
};

TEST(RecordingPlayer, HandsFramesOnAtTheirRecordedTimesShiftedToTheStart) {
  const fs::path path = tmp_file("player");
  {
    FrameRecordingWriter w(path);
    // Arrivals 10.000, 10.008, 10.020 s; captures 12 ms earlier (the camera's latency).
    w.write(record(0, 5, 9.988, 10.000, grey_jpeg(10)));
    w.write(record(1, 9, 9.996, 10.008, grey_jpeg(20)));
    w.write(record(0, 6, 10.008, 10.020, grey_jpeg(30)));
    w.close();
  }
  struct Got {
    int camera;
    double now_s, t_capture_s, t_arrival_s;
    std::uint32_t sequence;
    int value;
  };
  std::vector<Got> got;
  FakeClock clock;
  clock.now_ = 99.0;
  RecordingPlayer player(path, 100.0, [&](int camera, CapturedFrame f, auto, auto) {
    got.push_back(
        {camera, clock.now_, f.t_capture_s, f.t_arrival_s, f.sequence, f.grey.at<uchar>(0, 0)});
  });
  EXPECT_DOUBLE_EQ(player.next_due_s(), 100.0);
  EXPECT_EQ(player.deliver_until(99.999), 0);  // not yet
  EXPECT_EQ(play_recording(player, clock, {}), "");
  ASSERT_EQ(got.size(), 3u);
  const double want_now[] = {100.0, 100.008, 100.020};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(got[i].now_s, want_now[i], 1e-9) << i;  // handed on when due, not before
    EXPECT_NEAR(got[i].t_arrival_s, want_now[i], 1e-9) << i;
    EXPECT_NEAR(got[i].t_capture_s, want_now[i] - 0.012, 1e-9) << i;  // latency kept
  }
  EXPECT_EQ(got[1].camera, 1);
  EXPECT_EQ(got[1].sequence, 9u);
  EXPECT_NEAR(got[2].value, 30, 2);  // the decoded pixels (JPEG quality 90)
  EXPECT_TRUE(player.done());
  EXPECT_EQ(player.next_due_s(), std::numeric_limits<double>::infinity());
}

TEST(RecordingPlayer, ABadJpegIsCountedAndDamageLaterInTheFileIsReportedAfterTheGoodFrames) {
  const fs::path path = tmp_file("player_damage");
  {
    FrameRecordingWriter w(path);
    w.write(record(0, 0, 0.0, 0.0, grey_jpeg(10)));
    w.write(record(0, 1, 0.01, 0.01, {0x00, 0x01, 0x02}));  // not a JPEG
    w.write(record(0, 2, 0.02, 0.02, grey_jpeg(10)));
    w.write(record(0, 3, 0.03, 0.03, grey_jpeg(10)));
    w.close();
  }
  auto bytes = file_bytes(path);
  bytes.resize(bytes.size() - 7);  // the last record cut short
  put_bytes(path, bytes);
  int delivered = 0;
  FakeClock clock;
  RecordingPlayer player(path, 0.0, [&](int, CapturedFrame, auto, auto) { ++delivered; });
  const std::string error = play_recording(player, clock, {});
  EXPECT_THAT(error, HasSubstr(path.string() + ": offset "));
  EXPECT_THAT(error, HasSubstr("record cut short"));
  EXPECT_EQ(delivered, 2);
  EXPECT_EQ(player.decode_failures(), 1u);
  // The whole-file check refuses it before a run starts.
  CaptureSource source(1, 0.01, true);
  EXPECT_THROW(start_recording_playback(source, path, 0.0, {}, clock), RecordingError);
}

TEST(RecordingPlayer, PlaysThroughTheCaptureSourceToTheLoopAndEnds) {
  const fs::path path = tmp_file("player_source");
  {
    FrameRecordingWriter w(path);
    for (int i = 0; i < 12; ++i)
      w.write(record(i % 2, static_cast<std::uint32_t>(i / 2), 0.5 + i * 0.004, 0.51 + i * 0.004,
                     grey_jpeg(40 + i)));  // a live camera's frames differ (repeats are dropped)
    w.close();
  }
  FakeClock clock;
  clock.now_ = 3.0;
  CaptureSource source(2, 1.0 / 120.0, /*end_when_drained=*/true);
  // A played run records what it played (canefollow run --frames --record-frames).
  const fs::path again = tmp_file("player_source_again");
  FrameRecorder recorder(again);
  source.set_recorder(&recorder);
  start_recording_playback(source, path, 3.0, {{64, 48}, {64, 48}}, clock);
  std::vector<CameraFrame> frames;
  int reads = 0;
  while (source.read(clock.now_, frames)) {
    for (const CameraFrame& f : frames) {
      EXPECT_TRUE(f.has_image);
      EXPECT_EQ(f.image.size(), cv::Size(64, 48));
      EXPECT_GE(f.t_capture_s, 3.0 - 0.01 - 1e-9);
    }
    ASSERT_LT(++reads, 1'000'000);
    std::this_thread::yield();
  }
  source.stop();
  for (int c = 0; c < 2; ++c) {
    const CameraCaptureStats s = source.stats(c);
    EXPECT_EQ(s.frames.frames, 6u) << c;
    EXPECT_EQ(s.frames.drops, 0u) << c;
    EXPECT_TRUE(s.ended);
    EXPECT_EQ(s.end_reason, "");  // both played out to the end (4 ms apart)
    EXPECT_EQ(s.mailbox.taken + s.mailbox.overwritten, 6u);
  }
  // The same bytes, sequences and flags, the times on the run's clock: shifted by the start
  // (3.0 s) less the first arrival (0.51 s).
  recorder.close();
  FrameRecordingReader original(path), recorded(again);
  FrameRecord a, b;
  int n = 0;
  while (original.next(a)) {
    ASSERT_TRUE(recorded.next(b)) << n;
    EXPECT_EQ(b.camera, a.camera);
    EXPECT_EQ(b.sequence, a.sequence);
    EXPECT_EQ(b.flags, a.flags);
    EXPECT_EQ(b.jpeg, a.jpeg) << n;
    EXPECT_NEAR(b.t_capture_s, a.t_capture_s + 2.49, 1e-9);
    EXPECT_NEAR(b.t_arrival_s, a.t_arrival_s + 2.49, 1e-9);
    ++n;
  }
  EXPECT_EQ(n, 12);
  EXPECT_FALSE(recorded.next(b));
}

// A camera unplugged while recording: its frames stop at 0.19 s (after the start) while the
// other's go on to 0.49 s, 0.3 s more than kCameraStopsBeforeEnd_s. Its channel ends right
// after its last frame, at 3.19 s on the player clock (start 3.0 s), naming that time, like a
// device that is gone; the other camera ends with the playback, without a reason.
TEST(RecordingPlayer, ACameraWhoseFramesStopBeforeTheOthersEndsAfterItsLastFrame) {
  const fs::path path = tmp_file("player_unplugged");
  {
    FrameRecordingWriter w(path);
    for (int i = 0; i < 50; ++i) {
      for (int c = 0; c < (i < 20 ? 2 : 1); ++c) {
        w.write(record(c, static_cast<std::uint32_t>(i), 0.01 * i - 0.005, 0.01 * i,
                       grey_jpeg(20 + i)));
      }
    }
    w.close();
  }
  FakeClock clock;
  clock.now_ = 3.0;
  CaptureSource source(2, 0.01, /*end_when_drained=*/true);
  start_recording_playback(source, path, 3.0, {}, clock);
  std::vector<CameraFrame> frames;
  int reads = 0;
  while (source.read(clock.now_, frames)) {
    ASSERT_LT(++reads, 1'000'000);
    std::this_thread::yield();
  }
  source.stop();
  EXPECT_EQ(source.stats(1).end_reason, "the recording has no frames of it after t = 3.19 s");
  EXPECT_EQ(source.stats(1).frames.frames, 20u);
  EXPECT_TRUE(source.stats(0).ended);
  EXPECT_EQ(source.stats(0).end_reason, "");
  EXPECT_EQ(source.stats(0).frames.frames, 50u);
}

TEST(RecordingPlayer, AFrameOfAnotherSizeThanTheCamerasIsCountedNotHandedOn) {
  const fs::path path = tmp_file("player_size");
  {
    FrameRecordingWriter w(path);
    w.write(record(0, 0, 0.0, 0.0, grey_jpeg(40, 64, 48)));
    w.write(record(0, 1, 0.01, 0.01, grey_jpeg(40, 32, 24)));  // not the configured 64x48
    w.write(record(5, 0, 0.02, 0.02, grey_jpeg(40)));          // a camera the source lacks
    w.close();
  }
  FakeClock clock;
  CaptureSource source(1, 0.01, /*end_when_drained=*/true);
  start_recording_playback(source, path, 0.0, {{64, 48}}, clock);
  std::vector<CameraFrame> frames;
  int n = 0;
  while (source.read(clock.now_, frames)) n += static_cast<int>(frames.size());
  source.stop();
  const CameraCaptureStats s = source.stats(0);
  EXPECT_EQ(s.frames.frames, 1u);
  EXPECT_EQ(s.decode_failures, 1u);
  EXPECT_EQ(n, 1);
}

/// Image frames of a fixed picture at given times.
class FakeCameras final : public CameraSource {
 public:
  bool read(double t_s, std::vector<CameraFrame>& frames) override {
    frames.clear();
    if (t_s > 0.05) return false;
    for (int c = 0; c < 2; ++c) {
      CameraFrame f;
      f.camera = c;
      f.t_capture_s = t_s - 0.012;
      f.has_image = true;
      f.image = cv::Mat(48, 64, CV_8UC1, cv::Scalar(60 + 100 * c));
      frames.push_back(f);
    }
    CameraFrame geometric;  // no image: passed on, not recorded
    geometric.camera = 3;
    frames.push_back(geometric);
    return true;
  }
};

TEST(RecordingCameras, RecordsEveryImageFrameWithItsTimesAndPassesFramesOn) {
  const fs::path path = tmp_file("recording_cameras");
  FakeCameras inner;
  {
    RecordingCameras rec(inner, path);
    std::vector<CameraFrame> frames;
    for (int i = 0; i < 10 && rec.read(i * 0.01, frames); ++i) EXPECT_EQ(frames.size(), 3u);
    rec.close();
    EXPECT_EQ(rec.records(), 12u);  // 6 ticks (t <= 0.05) of 2 image frames
  }
  FrameRecordingReader rd(path);
  FrameRecord r;
  int n = 0;
  while (rd.next(r)) {
    const double t_s = (n / 2) * 0.01;
    EXPECT_EQ(r.camera, n % 2);
    EXPECT_EQ(r.sequence, static_cast<std::uint32_t>(n / 2));
    EXPECT_TRUE(same_bits(r.t_capture_s, t_s - 0.012));
    EXPECT_TRUE(same_bits(r.t_arrival_s, t_s));
    const cv::Mat back = decode_mjpeg_grey(r.jpeg, {64, 48});
    ASSERT_FALSE(back.empty());
    EXPECT_NEAR(back.at<uchar>(10, 10), 60 + 100 * (n % 2), 1);
    ++n;
  }
  EXPECT_EQ(n, 12);
}

TEST(FrameRecorder, WritesFramesOfSeveralThreadsWithArrivalsInOrder) {
  const fs::path path = tmp_file("recorder");
  {
    FrameRecorder rec(path);
    const auto jpeg = grey_jpeg(50);
    auto producer = [&](int camera) {
      for (int i = 0; i < 200; ++i)
        rec.push(camera, static_cast<std::uint32_t>(i), i * 0.008, i * 0.008 + 0.001 * camera,
                 jpeg);
    };
    std::thread a(producer, 0), b(producer, 1);
    a.join();
    b.join();
    rec.close();
    EXPECT_EQ(rec.written() + rec.dropped(), 400u);
    EXPECT_EQ(rec.dropped(), 0u);  // 400 x ~1 kB is far below the queue's 64 MiB
  }
  const RecordingSummary s = scan_recording(path);  // throws if arrivals went backwards
  EXPECT_EQ(s.records, 400u);
}

TEST(FrameRecorder, AFullQueueDropsAndCountsInsteadOfWaiting) {
  FrameRecorder rec(tmp_file("recorder_full"), /*max_queued_bytes=*/1);
  rec.push(0, 0, 0, 0, grey_jpeg(1));  // larger than the whole queue
  rec.close();
  EXPECT_EQ(rec.dropped(), 1u);
  EXPECT_EQ(rec.written(), 0u);
}

}  // namespace
}  // namespace canefollow::capture
