#pragma once
// Image-mode sensing (spec/simulation.md, "Cameras and detections"): every camera's 8-bit
// image is rendered from the world's scene (the AprilTag library's own bitmaps on the calf
// attachments, calves occluding, background clutter, noise, motion blur, lighting), and the
// loop runs the real detector on it. Same latency, shake, dropped frames and scenario events
// as the geometric mode.
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "canefollow/backends/seam.hpp"
#include "canefollow/config/config.hpp"
#include "canefollow/sim/frame_schedule.hpp"
#include "canefollow/sim/render.hpp"
#include "canefollow/sim/world.hpp"

namespace canefollow::sim {

class ImageCameras {
 public:
  ImageCameras(const Config& cfg, const SimWorld& world, std::uint64_t seed);
  /// Renders the frames whose delivery time (capture + latency) has come by `t_s`, each of the
  /// scene at its capture time, in capture order: the same free-running schedule as the
  /// geometric mode (FrameSchedule).
  void read(double t_s, const SceneHistory& history, std::vector<CameraFrame>& frames);

 private:
  bool camera_failed(int camera, double t_s) const;
  bool camera_frozen(int camera, double t_s) const;
  bool tag_hidden(int tag_id, int leg, double t_s) const;

  Config cfg_;
  const SimWorld& world_;
  std::vector<Renderer> renderers_;
  std::vector<Pose3> X_body_cam_;
  std::vector<double> lighting_;  // a slowly drifting exposure gain per camera
  CameraSensingParameters params_;
  std::mt19937 rng_;
  std::vector<RenderTag> tags_;
  std::vector<RenderCylinder> cylinders_;
  std::optional<FrameSchedule> schedule_;
  std::vector<CameraFrame> last_frame_;  // delivered again while a camera is frozen
};

}  // namespace canefollow::sim
