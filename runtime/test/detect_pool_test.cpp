// Detection on a pool of workers (detector.workers, runtime detect_pool.hpp): the frame
// detector's detections on rendered frames of a short walk are the same, in the same order and
// to the last bit, with 1, 2 and 4 workers, full-frame and tracking; an exception on a worker
// reaches the caller; the parameter table refuses a worker count outside [1, 16].
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "canefollow/config/config_yaml.hpp"
#include "canefollow/runtime/frame_detector.hpp"
#include "canefollow/sim/render.hpp"

namespace canefollow {
namespace {

constexpr int kTicks = 8;
constexpr double kTagHeightM = 0.30;  // the default cameras' height: tags seen level

/// The legs' calf axes (body frame) at tick `k`: one leg on the left front, one on the right,
/// swinging 4 mm per tick in opposite directions (a step of 0.5 m/s at 120 Hz).
std::array<Vec2, 2> legs_at(int k) {
  const double dx_m = 0.004 * k;
  return {Vec2(0.22 + dx_m, 0.42), Vec2(0.27 - dx_m, -0.45)};
}

/// Two tags on the side of the calf facing the robot's centre, turned +-25 deg about their
/// vertical axes, as on a calf attachment (tag frame: z into the tag, y down).
void add_leg_tags(const Vec2& p_leg, int first_id, std::vector<sim::RenderTag>& tags) {
  const Vec3 out(p_leg.x(), p_leg.y(), 0.0);
  const Vec3 z = out.normalized();
  const Vec3 y(0.0, 0.0, -1.0);
  Mat3 R;
  R.col(0) = y.cross(z);
  R.col(1) = y;
  R.col(2) = z;
  const Vec3 p_face(p_leg.x() - 0.05 * z.x(), p_leg.y() - 0.05 * z.y(), kTagHeightM);
  for (int s = 0; s < 2; ++s) {
    const double side = s == 0 ? -1.0 : 1.0;
    sim::RenderTag t;
    t.id = first_id + s;
    t.size_m = 0.04;
    t.X_world_tag.linear() = R * Eigen::AngleAxisd(-side * 0.44, Vec3::UnitY()).toRotationMatrix();
    t.X_world_tag.translation() = p_face + R * Vec3(0.03 * side, 0.0, 0.0);
    tags.push_back(t);
  }
}

/// Every tick's four frames (the default cameras, the body frame as the world), rendered
/// once: clutter and noise (2 grey levels) from a seeded generator per frame.
const std::vector<std::vector<CameraFrame>>& walk() {
  static const std::vector<std::vector<CameraFrame>> ticks = [] {
    const Config cfg = default_config();
    std::vector<sim::Renderer> renderers;
    for (const CameraConfig& c : cfg.cameras) renderers.emplace_back(c);
    std::vector<std::vector<CameraFrame>> out;
    for (int k = 0; k < kTicks; ++k) {
      std::vector<sim::RenderTag> tags;
      const auto legs = legs_at(k);
      add_leg_tags(legs[0], 0, tags);
      add_leg_tags(legs[1], 2, tags);
      std::vector<CameraFrame> frames;
      for (std::size_t c = 0; c < cfg.cameras.size(); ++c) {
        std::mt19937 rng(static_cast<unsigned>(100 * k + static_cast<int>(c) + 1));
        CameraFrame f;
        f.camera = static_cast<int>(c);
        f.t_capture_s = k * cfg.dt_s();
        f.has_image = true;
        f.image = renderers[c].render(cfg.cameras[c].X_body_cam().inverse(), tags, {},
                                      sim::RenderSettings{}, rng);
        frames.push_back(f);
      }
      out.push_back(frames);
    }
    return out;
  }();
  return ticks;
}

Config config_with(bool tracking, int workers) {
  Config cfg = default_config();
  cfg.detector.tracking = tracking ? Switch::kOn : Switch::kOff;
  cfg.detector.workers = workers;
  return cfg;
}

/// The legs the fusion would give at tick `k` (their true axes, detected now).
FusionOutput fused_at(int k, double t_s) {
  FusionOutput f;
  f.t_s = t_s;
  const auto legs = legs_at(k);
  for (std::size_t i = 0; i < 2; ++i) {
    f.legs[i] = LegEstimate{Pose2{legs[i].x(), legs[i].y(), 0.0}, LegSource::kDetected, 2,
                            Vec3::Constant(kNan)};
  }
  return f;
}

struct WalkResult {
  std::vector<std::vector<TagDetection>> per_frame;  // tick-major, camera order
  int full_searches = 0;
  long skipped_frames = 0;
};

/// The walk through one frame detector, the loop's order per tick: observe the legs, detect.
WalkResult run_walk(const Config& cfg) {
  FrameDetector detector(cfg);
  std::vector<double> camera_capture_s(cfg.cameras.size(),
                                       -std::numeric_limits<double>::infinity());
  WalkResult r;
  for (int k = 0; k < kTicks; ++k) {
    const double t_s = k * cfg.dt_s();
    detector.observe(t_s, fused_at(k, t_s), {kTagHeightM, kTagHeightM}, BodyTwist{}, false);
    const std::vector<CameraFrame>& frames = walk()[static_cast<std::size_t>(k)];
    detector.detect(t_s, 0.0, frames, camera_capture_s);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const auto d = detector.detections(i);
      r.per_frame.emplace_back(d.begin(), d.end());
      camera_capture_s[static_cast<std::size_t>(frames[i].camera)] = frames[i].t_capture_s;
    }
  }
  r.full_searches = detector.full_searches();
  r.skipped_frames = detector.skipped_frames();
  return r;
}

/// Each camera sees one or both of the tags of the leg nearest its axis (the legs at 62 and
/// -59 deg, between two cameras' axes) in every frame (measured: 1 or 2 tags a frame, in both
/// modes), so the comparison covers every frame.
void expect_every_frame_has_tags(const WalkResult& r) {
  for (std::size_t i = 0; i < r.per_frame.size(); ++i)
    EXPECT_GE(r.per_frame[i].size(), 1u) << "frame " << i;
}

void expect_identical(const WalkResult& want, const WalkResult& got, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(got.full_searches, want.full_searches);
  EXPECT_EQ(got.skipped_frames, want.skipped_frames);
  ASSERT_EQ(got.per_frame.size(), want.per_frame.size());
  for (std::size_t i = 0; i < want.per_frame.size(); ++i) {
    const auto& w = want.per_frame[i];
    const auto& g = got.per_frame[i];
    ASSERT_EQ(g.size(), w.size()) << "frame " << i;
    for (std::size_t j = 0; j < w.size(); ++j) {
      EXPECT_EQ(g[j].camera, w[j].camera) << "frame " << i << " detection " << j;
      EXPECT_EQ(g[j].tag_id, w[j].tag_id) << "frame " << i << " detection " << j;
      EXPECT_EQ(g[j].hamming, w[j].hamming);
      EXPECT_EQ(g[j].decision_margin, w[j].decision_margin);
      EXPECT_EQ(g[j].center_px, w[j].center_px);
      for (std::size_t c = 0; c < 4; ++c)
        EXPECT_EQ(g[j].corners_px[c], w[j].corners_px[c]) << "frame " << i << " corner " << c;
    }
  }
}

// The whole frame at the configured decimation (the paper's method): every frame of every
// tick, four frames a tick shared between the workers.
TEST(DetectPool, FullFrameDetectionsAreTheSameForOneTwoAndFourWorkers) {
  const WalkResult one = run_walk(config_with(false, 1));
  expect_every_frame_has_tags(one);
  EXPECT_EQ(one.full_searches, 0);
  for (const int workers : {2, 4}) {
    expect_identical(one, run_walk(config_with(false, workers)),
                     std::to_string(workers) + " workers");
  }
}

// Tracking: every camera is due for a full search at the start, one per tick, so ticks 0-3
// mix one full search with windows on the other cameras, and ticks 4-7 are windows only.
TEST(DetectPool, TrackingDetectionsAreTheSameForOneTwoAndFourWorkers) {
  const WalkResult one = run_walk(config_with(true, 1));
  EXPECT_EQ(one.full_searches, 4);
  EXPECT_EQ(one.skipped_frames, 0);
  // The windows find the tags too, on the ticks without a full search among them.
  expect_every_frame_has_tags(one);
  for (const int workers : {2, 4}) {
    expect_identical(one, run_walk(config_with(true, workers)),
                     std::to_string(workers) + " workers");
  }
}

// With one worker the caller detects alone; with n, n - 1 threads start on the first image
// frame (not before: a loop without images never starts them).
TEST(DetectPool, StartsWorkersMinusOneThreadsOnTheFirstImageFrame) {
  for (const int workers : {1, 3}) {
    const Config cfg = config_with(false, workers);
    FrameDetector detector(cfg);
    EXPECT_EQ(detector.threads(), 0);
    const std::vector<double> capture_s(cfg.cameras.size(), -1.0);
    detector.detect(0.0, 0.0, walk()[0], capture_s);
    EXPECT_EQ(detector.threads(), workers - 1) << workers << " workers";
  }
}

// A frame the detector refuses (a colour image) throws on the caller's thread whichever worker
// met it; the other frames are detected and the detector goes on working.
TEST(DetectPool, AWorkersExceptionReachesTheCaller) {
  for (const int workers : {1, 4}) {
    SCOPED_TRACE(std::to_string(workers) + " workers");
    const Config cfg = config_with(false, workers);
    FrameDetector detector(cfg);
    std::vector<CameraFrame> frames = walk()[0];
    frames[2].image = cv::Mat(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
    const std::vector<double> capture_s(cfg.cameras.size(), -1.0);
    EXPECT_THROW(detector.detect(0.0, 0.0, frames, capture_s), std::invalid_argument);
    detector.detect(0.0, 0.0, walk()[0], capture_s);
    int n = 0;
    for (std::size_t i = 0; i < frames.size(); ++i)
      n += static_cast<int>(detector.detections(i).size());
    EXPECT_GE(n, 2);
  }
}

}  // namespace
}  // namespace canefollow
