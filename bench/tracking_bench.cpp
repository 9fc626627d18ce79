// Tracking detection against full-frame detection on the same rendered frames of a walk
// (docs/perception.md, "Tracking detection"): the image mode's four cameras over two seconds
// of the paper path (P1, asphalt, seed 1, the realistic world), the robot held at its target
// by the ground-truth follower; rendered before the timing.
//
//   BM_FullFrame/decimate_x10:N   the whole frame at decimate N / 10, the robot's thresholds
//   BM_Tracking/window_px:N       FrameDetector with detector.tracking on: windows around the
//                                 fused legs (LegFusion on its own detections, outside the
//                                 timing), full searches at detector.full_search_hz
//   BM_FullFramePool/workers:N    FrameDetector, tracking off, detector.workers N: each tick's
//                                 four frames whole, side by side; wall time
//   BM_TrackingPool/workers:N     BM_Tracking at the default window_px with N workers; wall time
//
// items_per_second counts frames (skipped frames and full searches included). Counters,
// against full-frame detection at decimate 1 with the library's white-black threshold (5):
// recall (same camera frame and id), corners_within_0p1 (of those, all four corners within
// 0.1 px), leg_recall (ticks a leg is detected by the reference on which it is detected).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "../backends/sim/test/follower.hpp"
#include "canefollow/fusion/leg_fusion.hpp"
#include "canefollow/fusion/types.hpp"
#include "canefollow/kinematics/mecanum.hpp"
#include "canefollow/perception/pose.hpp"
#include "canefollow/runtime/frame_detector.hpp"
#include "canefollow/sim/image_cameras.hpp"
#include "canefollow/sim/world.hpp"

namespace {

using namespace canefollow;

struct Tick {
  double t_s = 0.0;
  std::vector<CameraFrame> frames;
  BodyTwist twist;
};

constexpr double kFirstS = 2.0;  // the person is acquired at about 2.1 s
constexpr double kLastS = 4.0;

const std::vector<Tick>& walk_ticks() {
  static const std::vector<Tick> ticks = [] {
    const Config cfg = default_config();
    const sim::Scenario sc =
        sim::load_scenario("paper-path", std::string(CANEFOLLOW_SOURCE_DIR) + "/scenarios");
    sim::SimWorld world(cfg, sc, sim::subject_by_name("P1"), sim::Ground::kAsphalt, 1);
    sim::ImageCameras cameras(cfg, world, 1);
    const MecanumKinematics kinematics(cfg.base);
    std::vector<Tick> out;
    std::vector<CameraFrame> frames;
    const double dt_s = 0.002;
    double next_tick_s = cfg.dt_s();
    while (world.time_s() < kLastS) {
      const WheelSpeeds w = sim::testing::truth_follower(world, cfg);
      world.step(dt_s, w);
      if (world.time_s() + 1e-12 < next_tick_s) continue;
      next_tick_s += cfg.dt_s();
      cameras.read(world.time_s(), world.scene_history(), frames);
      if (world.time_s() < kFirstS) continue;
      Tick t;
      t.t_s = world.time_s();
      t.twist = kinematics.forward(w);
      for (const CameraFrame& f : frames) {
        CameraFrame copy = f;
        copy.image = f.image.clone();
        t.frames.push_back(copy);
      }
      out.push_back(t);
    }
    return out;
  }();
  return ticks;
}

std::size_t frame_count(const std::vector<Tick>& ticks) {
  std::size_t n = 0;
  for (const Tick& t : ticks) n += t.frames.size();
  return n;
}

/// The reference: every frame at decimate 1 with the library's own white-black threshold.
const std::vector<std::vector<TagDetection>>& reference_detections() {
  static const std::vector<std::vector<TagDetection>> ref = [] {
    DetectorConfig c;
    c.decimate = 1.0;
    c.min_white_black_diff = kLibraryMinWhiteBlackDiff;
    Detector detector("tag36h11", c);
    std::vector<std::vector<TagDetection>> out;
    for (const Tick& t : walk_ticks()) {
      for (const CameraFrame& f : t.frames) out.push_back(detector.detect(f.image, f.camera));
    }
    return out;
  }();
  return ref;
}

struct Agreement {
  double recall = 0.0;
  double corners_within_0p1 = 0.0;
  double leg_recall = 0.0;
};

/// `got[i]` the detections of frame i (in walk_ticks() order).
Agreement agreement(const std::vector<std::vector<TagDetection>>& got) {
  const auto& ref = reference_detections();
  const Config cfg = default_config();
  long n_ref = 0, n_found = 0, n_corners = 0, leg_ref = 0, leg_found = 0;
  std::size_t i = 0;
  for (const Tick& t : walk_ticks()) {
    std::array<bool, 2> ref_leg{false, false};
    std::array<bool, 2> got_leg{false, false};
    for (std::size_t f = 0; f < t.frames.size(); ++f, ++i) {
      for (const TagDetection& w : ref[i]) {
        const Leg leg = assign_tag(w.tag_id, cfg.tags).leg;
        if (leg != Leg::kNone) ref_leg[static_cast<std::size_t>(leg)] = true;
        ++n_ref;
        for (const TagDetection& g : got[i]) {
          if (g.tag_id != w.tag_id) continue;
          ++n_found;
          double e = 0.0;
          for (std::size_t k = 0; k < 4; ++k)
            e = std::max(e, (g.corners_px[k] - w.corners_px[k]).norm());
          n_corners += e < 0.1 ? 1 : 0;
          break;
        }
      }
      for (const TagDetection& g : got[i]) {
        const Leg leg = assign_tag(g.tag_id, cfg.tags).leg;
        if (leg != Leg::kNone) got_leg[static_cast<std::size_t>(leg)] = true;
      }
    }
    for (std::size_t k = 0; k < 2; ++k) {
      leg_ref += ref_leg[k] ? 1 : 0;
      leg_found += ref_leg[k] && got_leg[k] ? 1 : 0;
    }
  }
  Agreement a;
  a.recall = n_ref == 0 ? 1.0 : static_cast<double>(n_found) / static_cast<double>(n_ref);
  a.corners_within_0p1 =
      n_found == 0 ? 1.0 : static_cast<double>(n_corners) / static_cast<double>(n_found);
  a.leg_recall = leg_ref == 0 ? 1.0 : static_cast<double>(leg_found) / static_cast<double>(leg_ref);
  return a;
}

void set_counters(benchmark::State& state, const Agreement& a, std::size_t frames) {
  state.counters["recall"] = a.recall;
  state.counters["corners_within_0p1"] = a.corners_within_0p1;
  state.counters["leg_recall"] = a.leg_recall;
  state.counters["frames"] = static_cast<double>(frames);
}

void BM_FullFrame(benchmark::State& state) {
  const std::vector<Tick>& ticks = walk_ticks();
  DetectorConfig c;  // the robot's: the thresholds from detector.sensor_noise_grey
  c.decimate = static_cast<double>(state.range(0)) / 10.0;
  Detector detector("tag36h11", c);
  std::vector<const CameraFrame*> frames;
  std::vector<std::vector<TagDetection>> got;
  for (const Tick& t : ticks) {
    for (const CameraFrame& f : t.frames) {
      frames.push_back(&f);
      got.push_back(detector.detect(f.image, f.camera));
    }
  }
  std::size_t i = 0;
  for (auto _ : state) {
    const auto tags = detector.detect(frames[i]->image, frames[i]->camera);
    benchmark::DoNotOptimize(tags.data());
    i = (i + 1) % frames.size();
  }
  state.SetItemsProcessed(state.iterations());
  set_counters(state, agreement(got), frames.size());
}
BENCHMARK(BM_FullFrame)->Arg(15)->Arg(10)->ArgName("decimate_x10")->Unit(benchmark::kMillisecond);

/// One pass over the walk with the tracking detector and the leg fusion (the loop's order:
/// detect, pose, fuse, observe). `got` (when given) receives each frame's detections.
void tracking_pass(FrameDetector& detector, LegFusion& fusion, benchmark::State* state,
                   std::vector<std::vector<TagDetection>>* got, long& full_searches) {
  const Config cfg = default_config();
  const std::vector<Tick>& ticks = walk_ticks();
  std::vector<double> camera_capture_s(cfg.cameras.size(), -1e9);
  std::vector<TagPose> poses;
  std::array<double, 2> leg_tag_z_m{kNan, kNan};
  double latency_s = 0.0;
  for (const Tick& t : ticks) {
    detector.detect(t.t_s, latency_s, t.frames, camera_capture_s);
    if (state != nullptr) state->PauseTiming();
    poses.clear();
    double newest_s = -1.0;
    for (std::size_t i = 0; i < t.frames.size(); ++i) {
      const CameraFrame& f = t.frames[i];
      newest_s = std::max(newest_s, f.t_capture_s);
      auto& last = camera_capture_s[static_cast<std::size_t>(f.camera)];
      last = std::max(last, f.t_capture_s);
      const auto d = detector.detections(i);
      if (got != nullptr) got->emplace_back(d.begin(), d.end());
      for (const TagDetection& det : d) {
        poses.push_back(solve_tag_pose(det, cfg.cameras[static_cast<std::size_t>(det.camera)],
                                       cfg.tags.size_m));
      }
    }
    if (newest_s >= 0.0) latency_s = t.t_s - newest_s;
    const double t_estimate_s = newest_s >= 0.0 ? newest_s : t.t_s - latency_s;
    const FusionOutput& fused = fusion.update(t_estimate_s, poses, nullptr);
    for (const DetectionRecord& r : fused.detections) {
      if (r.used && r.leg != Leg::kNone)
        leg_tag_z_m[static_cast<std::size_t>(r.leg)] = r.X_body_tag.translation().z();
    }
    detector.observe(t_estimate_s, fused, leg_tag_z_m, t.twist, false);
    if (state != nullptr) state->ResumeTiming();
  }
  full_searches += detector.full_searches();
}

void BM_Tracking(benchmark::State& state) {
  Config cfg = default_config();
  cfg.detector.tracking = Switch::kOn;
  cfg.detector.window_px = static_cast<int>(state.range(0));
  FrameDetector detector(cfg);
  LegFusion fusion(cfg);
  std::vector<std::vector<TagDetection>> got;
  long full_searches = 0;
  tracking_pass(detector, fusion, nullptr, &got, full_searches);  // also creates the detectors
  const long skipped = detector.skipped_frames();
  const Agreement a = agreement(got);
  long timed_full = 0;
  for (auto _ : state) {
    state.PauseTiming();
    detector.reset();
    fusion.reset();
    state.ResumeTiming();
    tracking_pass(detector, fusion, &state, nullptr, timed_full);
  }
  const std::size_t frames = frame_count(walk_ticks());
  state.SetItemsProcessed(state.iterations() * static_cast<long>(frames));
  set_counters(state, a, frames);
  state.counters["full_searches"] = static_cast<double>(full_searches);
  state.counters["skipped_frames"] = static_cast<double>(skipped);
}
BENCHMARK(BM_Tracking)
    ->Arg(160)
    ->Arg(96)
    ->ArgName("window_px")
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

// The frame detector's worker pool (detector.workers): the same ticks, each tick's frames
// detected side by side. Wall time (the workers' CPU time is the process's, in the CPU column).
void BM_FullFramePool(benchmark::State& state) {
  Config cfg = default_config();
  cfg.detector.tracking = Switch::kOff;
  cfg.detector.workers = static_cast<int>(state.range(0));
  FrameDetector detector(cfg);
  const std::vector<Tick>& ticks = walk_ticks();
  // Every frame is new to it: the same ticks can be detected again.
  const std::vector<double> camera_capture_s(cfg.cameras.size(), -1e9);
  std::size_t i = 0;
  long frames = 0;
  for (auto _ : state) {
    const Tick& t = ticks[i];
    detector.detect(t.t_s, 0.0, t.frames, camera_capture_s);
    benchmark::DoNotOptimize(detector.detections(0).data());
    frames += static_cast<long>(t.frames.size());
    i = (i + 1) % ticks.size();
  }
  state.SetItemsProcessed(frames);
  state.counters["threads_started"] = detector.threads();
}
BENCHMARK(BM_FullFramePool)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("workers")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

void BM_TrackingPool(benchmark::State& state) {
  Config cfg = default_config();
  cfg.detector.tracking = Switch::kOn;
  cfg.detector.workers = static_cast<int>(state.range(0));
  FrameDetector detector(cfg);
  LegFusion fusion(cfg);
  long full_searches = 0;
  tracking_pass(detector, fusion, nullptr, nullptr, full_searches);  // creates the pool
  for (auto _ : state) {
    state.PauseTiming();
    detector.reset();
    fusion.reset();
    state.ResumeTiming();
    tracking_pass(detector, fusion, &state, nullptr, full_searches);
  }
  const std::size_t frames = frame_count(walk_ticks());
  state.SetItemsProcessed(state.iterations() * static_cast<long>(frames));
  state.counters["threads_started"] = detector.threads();
}
BENCHMARK(BM_TrackingPool)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("workers")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
