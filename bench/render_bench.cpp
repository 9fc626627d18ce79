// Image-mode simulation cost: rendering one 640x480 camera frame and detecting its tags.
#include <benchmark/benchmark.h>

#include <algorithm>

#include "canefollow/perception/detector.hpp"
#include "canefollow/sim/render.hpp"

namespace {

using canefollow::Pose3;
using canefollow::Vec3;

canefollow::CameraConfig camera() {
  canefollow::CameraConfig cam;  // 640x480, fx = fy = 420
  cam.distortion = {-0.28, 0.09, 0.0012, -0.0008, -0.012};
  return cam;
}

std::vector<canefollow::sim::RenderTag> two_tags() {
  std::vector<canefollow::sim::RenderTag> tags(2);
  for (int i = 0; i < 2; ++i) {
    tags[static_cast<size_t>(i)].id = i;
    tags[static_cast<size_t>(i)].X_world_tag.translation() = Vec3(-0.05 + 0.1 * i, 0.0, 0.5);
  }
  return tags;
}

void BM_Render(benchmark::State& state) {
  const canefollow::sim::Renderer renderer(camera());
  const auto tags = two_tags();
  canefollow::sim::RenderSettings settings;
  std::mt19937 rng(1);
  for (auto _ : state) {
    const cv::Mat img = renderer.render(Pose3::Identity(), tags, {}, settings, rng);
    benchmark::DoNotOptimize(img.data);
  }
}
BENCHMARK(BM_Render)->Unit(benchmark::kMillisecond);

// Args: decimate, noise sigma (grey levels).
void BM_RenderAndDetect(benchmark::State& state) {
  const canefollow::sim::Renderer renderer(camera());
  const auto tags = two_tags();
  canefollow::sim::RenderSettings settings;
  settings.noise_sigma = static_cast<double>(state.range(1));
  canefollow::DetectorConfig config;
  config.decimate = static_cast<double>(state.range(0));
  canefollow::Detector detector("tag36h11", config);
  std::mt19937 rng(1);
  size_t found = 0;
  for (auto _ : state) {
    const cv::Mat img = renderer.render(Pose3::Identity(), tags, {}, settings, rng);
    found += detector.detect(img, 0).size();
  }
  state.counters["tags_per_frame"] =
      static_cast<double>(found) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_RenderAndDetect)
    ->ArgsProduct({{1, 2}, {0, 2}})
    ->ArgNames({"decimate", "noise"})
    ->Unit(benchmark::kMillisecond);

// Frames like the robot's: eight tags at 0.35-0.7 m, turned up to 55 deg, two calves in
// front, the default clutter and sensor noise (2 grey levels), the distorted lens; 24 frames
// with the scene shifted sideways by 5 mm a frame, rendered before the timing.
std::vector<cv::Mat> rendered_frames() {
  const canefollow::sim::Renderer renderer(camera());
  canefollow::sim::RenderSettings settings;
  std::mt19937 rng(1);
  std::vector<cv::Mat> frames;
  for (int f = 0; f < 24; ++f) {
    const double shift_m = 0.005 * (f - 12);
    std::vector<canefollow::sim::RenderTag> tags(8);
    for (int i = 0; i < 8; ++i) {
      auto& t = tags[static_cast<size_t>(i)];
      const double z_m = 0.35 + 0.05 * i;
      t.id = i;
      t.X_world_tag.linear() =
          Eigen::AngleAxisd((i % 3 - 1) * 55.0 * M_PI / 180.0, Vec3::UnitY()).toRotationMatrix();
      t.X_world_tag.translation() =
          Vec3((i % 4 - 1.5) * 0.3 * z_m + shift_m, (i < 4 ? -0.2 : 0.2) * z_m, z_m);
    }
    std::vector<canefollow::sim::RenderCylinder> calves(2);
    calves[0].p_world_a = Vec3(-0.16 - shift_m, -0.5, 0.3);
    calves[0].p_world_b = Vec3(-0.16 - shift_m, 0.5, 0.3);
    calves[0].radius_m = 0.02;
    calves[1].p_world_a = Vec3(0.02 - shift_m, -0.5, 0.3);
    calves[1].p_world_b = Vec3(0.02 - shift_m, 0.5, 0.3);
    calves[1].radius_m = 0.015;
    frames.push_back(renderer.render(Pose3::Identity(), tags, calves, settings, rng));
  }
  return frames;
}

// Detection alone on rendered_frames(), frames per second (items). Args: decimate x 10, and
// the white-black threshold: 5 the library's, 0 the robot's (from detector.sensor_noise_grey).
// Counters, over the 24 frames once before the timing: tags per frame, and how many of the
// library threshold's detections this one also finds (same id, corners within 0.1 px).
void BM_DetectRendered(benchmark::State& state) {
  const std::vector<cv::Mat> frames = rendered_frames();
  canefollow::DetectorConfig config;
  config.decimate = static_cast<double>(state.range(0)) / 10.0;
  config.min_white_black_diff = static_cast<int>(state.range(1));
  canefollow::Detector detector("tag36h11", config);
  canefollow::DetectorConfig library_config = config;
  library_config.min_white_black_diff = canefollow::kLibraryMinWhiteBlackDiff;
  canefollow::Detector library("tag36h11", library_config);
  size_t found = 0;
  size_t reference = 0;
  size_t matched = 0;
  for (const cv::Mat& frame : frames) {
    const auto got = detector.detect(frame, 0);
    const auto want = library.detect(frame, 0);
    found += got.size();
    reference += want.size();
    for (const auto& w : want) {
      for (const auto& g : got) {
        double error_px = 0.0;
        for (size_t k = 0; k < 4; ++k)
          error_px = std::max(error_px, (g.corners_px[k] - w.corners_px[k]).norm());
        if (g.tag_id == w.tag_id && error_px < 0.1) {
          ++matched;
          break;
        }
      }
    }
  }
  size_t i = 0;
  for (auto _ : state) {
    const auto tags = detector.detect(frames[i], 0);
    benchmark::DoNotOptimize(tags.data());
    i = (i + 1) % frames.size();
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["tags_per_frame"] =
      static_cast<double>(found) / static_cast<double>(frames.size());
  state.counters["library_tags_kept"] =
      reference == 0 ? 1.0 : static_cast<double>(matched) / static_cast<double>(reference);
  state.counters["white_black_diff"] = canefollow::min_white_black_diff_for(config);
}
BENCHMARK(BM_DetectRendered)
    ->ArgsProduct({{10, 15, 20}, {5, 0}})
    ->ArgNames({"decimate_x10", "white_black_diff"})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
