// Image-mode simulation cost: rendering one 640x480 camera frame and detecting its tags.
#include <benchmark/benchmark.h>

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

}  // namespace

BENCHMARK_MAIN();
