#pragma once
// Image-mode sensing (spec/simulation.md, "Cameras and detections"): every camera's 8-bit
// image is rendered from the world's scene (the AprilTag library's own bitmaps on the calf
// attachments, calves occluding, background clutter, noise, motion blur, lighting), and the
// loop runs the real detector on it. Same latency, shake, dropped frames and scenario events
// as the geometric mode. With Scenario::world.image_effects a real camera's effects are added
// (lens blur, calves blurred by their own motion, vignetting, auto-gain steps after the
// scene's brightness changes, signal-dependent sensor noise, MJPEG), all drawn from a
// generator of their own.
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

/// A real camera's effects on its image (RenderSettings::effects), for the image mode with
/// Scenario::world.image_effects. Sources: docs/simulation-parameters.md ("Image effects").
CameraEffects realistic_camera_effects();

/// The brightness of a camera's frames under a changing scene (sun and shade, a door, a
/// passing shadow) with the camera's exposure fixed (Config::camera_exposure_s) and its gain
/// automatic: the scene steps by a random number of stops at random times (a Poisson
/// process), and the auto gain follows with a first-order lag, in whole gain steps.
struct ExposureChangeParameters {
  double scene_step_rate_hz = 0.2;      // scene brightness steps per second (estimate)
  double scene_step_sigma_stops = 0.5;  // each step: Gaussian, stops (log2 of brightness)
  double max_scene_stops = 1.5;         // the scene stays within this of the nominal
  double gain_tau_s = 0.25;             // the auto gain's time constant (UVC cameras: 5-15 frames)
  double gain_step_stops = 1.0 / 8.0;   // the gain changes in these steps
};

class AutoExposure {
 public:
  explicit AutoExposure(const ExposureChangeParameters& p = {}) : p_(p) {}
  /// Advances by `dt_s` (drawing scene steps from `rng`); returns the frame's brightness
  /// factor, 2^(scene - gain) stops.
  double step(double dt_s, std::mt19937& rng);
  /// A step of the scene's brightness by `stops` (as a drawn one).
  void scene_step(double stops);
  double scene_stops() const { return scene_stops_; }
  /// The camera's gain, stops below nominal (it compensates scene_stops()).
  double gain_reduction_stops() const { return gain_quantised_stops_; }
  int scene_steps() const { return scene_steps_; }

 private:
  ExposureChangeParameters p_;
  double scene_stops_ = 0.0;
  double gain_stops_ = 0.0;  // the continuous loop state
  double gain_quantised_stops_ = 0.0;
  int scene_steps_ = 0;
};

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
  // A frame to render: the scene as the camera sees it and the seeds of its randomness.
  struct RenderJob {
    std::size_t frame_index = 0;
    int camera = 0;
    Pose3 X_cam_world = Pose3::Identity();
    std::vector<RenderTag> tags;
    std::vector<RenderCylinder> cylinders;
    RenderSettings settings;
    std::mt19937::result_type seed = 0;
    std::mt19937::result_type effects_seed = 0;
  };
  RenderJob& next_job();
  void render_jobs(std::vector<CameraFrame>& frames);

  Config cfg_;
  const SimWorld& world_;
  std::vector<Renderer> renderers_;
  std::vector<Pose3> X_body_cam_;
  std::vector<double> lighting_;  // a slowly drifting exposure gain per camera
  CameraSensingParameters params_;
  std::mt19937 rng_;
  // The image effects (Scenario::world.image_effects): their settings, each camera's auto
  // exposure, and their own generator (the trial's seed ^ a constant), so that with them off
  // rng_'s draws, and the frames, are the ideal world's.
  bool effects_on_ = false;
  CameraEffects effects_;
  std::vector<AutoExposure> exposure_;
  std::vector<double> t_last_frame_s_;
  std::mt19937 effects_rng_;
  std::optional<FrameSchedule> schedule_;
  std::vector<CameraFrame> last_frame_;  // delivered again while a camera is frozen
  std::vector<RenderJob> jobs_;          // this read's frames to render (reused)
  std::size_t n_jobs_ = 0;
};

}  // namespace canefollow::sim
