// The image-mode cameras under a scenario's camera_fail: a failed camera delivers no frame at
// all while it is failed (a dead USB camera: no image, not a black one), the other cameras
// deliver theirs, and the failed one delivers again afterwards. The loop's camera health
// monitor counts on that (fusion/camera_health.hpp: a camera without frames for
// health.frame_timeout_s raises its event).
#include "canefollow/sim/image_cameras.hpp"

#include <gtest/gtest.h>

#include <array>
#include <string>
#include <vector>

#include "canefollow/sim/world.hpp"

namespace canefollow::sim {
namespace {

TEST(ImageCameras, AFailedCameraDeliversNoFrameWhileFailed) {
  const Config cfg = default_config();
  Scenario scenario = load_scenario("walk", std::string(CANEFOLLOW_SOURCE_DIR) + "/scenarios");
  Event fail;
  fail.type = EventType::kCameraFail;
  fail.camera = 1;
  fail.t_s = 0.10;
  fail.duration_s = 0.15;
  scenario.events = {fail};
  SimWorld world(cfg, scenario, subject_by_name("P1"), Ground::kAsphalt, 3);
  ImageCameras cameras(cfg, world, 3);
  // Frames by camera: captured before, during and after the failure (at 120 Hz about 12,
  // 18 and 12 of them per camera in 0.10, 0.15 and 0.10 s).
  std::array<std::array<int, 3>, 4> count{};
  std::vector<CameraFrame> frames;
  const double dt = 0.002;
  for (int step = 1; step <= 175; ++step) {  // 0.35 s
    world.step(dt, WheelSpeeds{});
    if (step % 4 != 0) continue;  // read every 8 ms
    cameras.read(world.time_s(), world.scene_history(), frames);
    for (const CameraFrame& f : frames) {
      ASSERT_TRUE(f.has_image);
      const int phase = f.t_capture_s < fail.t_s ? 0 : fail.active(f.t_capture_s) ? 1 : 2;
      ++count[static_cast<std::size_t>(f.camera)][static_cast<std::size_t>(phase)];
    }
  }
  EXPECT_EQ(count[1][1], 0) << "camera 1 delivered frames while failed";
  EXPECT_GE(count[1][0], 5);
  EXPECT_GE(count[1][2], 5);
  for (int cam : {0, 2, 3}) {
    for (int phase = 0; phase < 3; ++phase)
      EXPECT_GE(count[static_cast<std::size_t>(cam)][static_cast<std::size_t>(phase)], 5)
          << "camera " << cam << ", phase " << phase;
  }
}

}  // namespace
}  // namespace canefollow::sim
