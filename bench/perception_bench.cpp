// Perception speed: the AprilTag detector on a real photo, and the per-tag pose solve
// (OpenCV IPPE-square, both solutions) against the AprilTag library's estimate_tag_pose.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "canefollow/perception/detector.hpp"
#include "canefollow/perception/pose.hpp"

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/apriltag_pose.h>
#include <apriltag/tag36h11.h>
}

namespace {

const char* const kPhoto =
    CANEFOLLOW_SHARED_DIR "/testdata/apriltag-photos/34139872896_defdb2f8d9_c.jpg";

cv::Mat load_photo() {
  cv::Mat gray = cv::imread(kPhoto, cv::IMREAD_GRAYSCALE);
  if (gray.empty()) throw std::runtime_error(std::string("cannot read ") + kPhoto);
  return gray;
}

canefollow::CameraConfig photo_camera() {
  canefollow::CameraConfig cam;
  cam.width = 799;
  cam.height = 533;
  cam.fx = cam.fy = 700.0;
  cam.cx = 399.0;
  cam.cy = 266.0;
  return cam;
}

void BM_DetectPhoto(benchmark::State& state) {
  const cv::Mat gray = load_photo();
  canefollow::DetectorConfig config;
  config.decimate = static_cast<double>(state.range(0));
  config.refine_edges = state.range(1) != 0;
  canefollow::Detector detector("tag36h11", config);
  size_t n = 0;
  for (auto _ : state) {
    const auto found = detector.detect(gray, 0);
    n = found.size();
    benchmark::DoNotOptimize(found.data());
  }
  state.counters["tags"] = static_cast<double>(n);
}
BENCHMARK(BM_DetectPhoto)
    ->ArgsProduct({{1, 2}, {0, 1}})
    ->ArgNames({"decimate", "refine"})
    ->Unit(benchmark::kMillisecond);

void BM_SolveTagPoseOpenCV(benchmark::State& state) {
  canefollow::Detector detector;
  const auto found = detector.detect(load_photo(), 0);
  if (found.empty()) throw std::runtime_error("no tag in the photo");
  const canefollow::CameraConfig cam = photo_camera();
  for (auto _ : state) {
    const canefollow::TagPose pose = canefollow::solve_tag_pose(found[0], cam, 0.1);
    benchmark::DoNotOptimize(pose.solutions[0].reproj_err_px);
  }
}
BENCHMARK(BM_SolveTagPoseOpenCV)->Unit(benchmark::kMicrosecond);

void BM_EstimateTagPoseAprilTag(benchmark::State& state) {
  const cv::Mat gray = load_photo();
  apriltag_family_t* family = tag36h11_create();
  apriltag_detector_t* td = apriltag_detector_create();
  apriltag_detector_add_family_bits(td, family, 1);
  image_u8_t im{gray.cols, gray.rows, static_cast<int32_t>(gray.step[0]),
                const_cast<uint8_t*>(gray.ptr<uint8_t>(0))};
  zarray_t* dets = apriltag_detector_detect(td, &im);
  apriltag_detection_t* det = nullptr;
  zarray_get(dets, 0, &det);
  const canefollow::CameraConfig cam = photo_camera();
  apriltag_detection_info_t info{det, 0.1, cam.fx, cam.fy, cam.cx + 0.5, cam.cy + 0.5};
  for (auto _ : state) {
    apriltag_pose_t pose{};
    const double err = estimate_tag_pose(&info, &pose);
    benchmark::DoNotOptimize(err);
    // matd_destroy is not exported by Debian's library; a matd_t is one calloc'd block.
    std::free(pose.R);
    std::free(pose.t);
  }
  apriltag_detections_destroy(dets);
  apriltag_detector_destroy(td);
  tag36h11_destroy(family);
}
BENCHMARK(BM_EstimateTagPoseAprilTag)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
