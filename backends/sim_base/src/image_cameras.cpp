#include "canefollow/sim/image_cameras.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/core/utility.hpp>

namespace canefollow::sim {

namespace {
// Trousers over the calf: the occluding silhouette is a little wider than the calf and
// darker than the background on average (an estimate; clothes vary).
constexpr double kTrouserExtraRadiusM = 0.01;
constexpr std::uint8_t kTrouserGray = 70;
constexpr double kBackgroundDistanceM = 1.5;  // where the background's blur is evaluated
// Sensor noise of a small 640x480 global-shutter sensor at indoor/outdoor exposure: about
// 2 grey levels rms (estimate from typical USB camera noise).
constexpr double kImageNoiseSigma = 2.0;
// The robot's default belief about its sensor's noise (which sets the detector's white-black
// threshold) is this noise, so a default trial's detector is tuned to the frames it gets.
static_assert(DetectorConfig{}.sensor_noise_grey == kImageNoiseSigma);
// The image effects' generator: the trial's seed ^ this.
constexpr std::uint64_t kEffectsSeedXor = 0x1ae5eff3c7u;
}  // namespace

CameraEffects realistic_camera_effects() {
  CameraEffects e;
  // An M12 lens on a 1/3" VGA sensor (7.5 um pixels, Nyquist 67 lp/mm): a Gaussian PSF of
  // sigma s has MTF exp(-2 pi^2 s^2 f^2); MTF 0.5 at Nyquist on axis gives 0.4 px, the fixed
  // focus's defocus over 0.3-1 m adds about 0.2 px; the field edge about half the axis MTF.
  e.lens_blur_sigma_px = 0.45;
  e.lens_blur_corner_sigma_px = 0.8;
  // Relative illumination at the corner of a wide (80-90 deg) M12 lens: 41-46 % (datasheet).
  e.vignetting_corner = 0.45;
  // A small global-shutter sensor's photon transfer (EMVA 1288 datasheets of 3-3.5 um
  // pixels): 10.5 ke- full well, 2.2 e- read noise; 2 dB of analog gain at the nominal
  // exposure gives 2.0 grey levels rms at mid grey, the detector's sensor_noise_grey.
  e.full_well_e = 10500.0;
  e.read_noise_e = 2.2;
  e.analog_gain = 1.25;
  // UVC MJPEG: the camera chooses the quality; 60-85 is typical (jhead on a UVC camera's
  // frames: 64).
  e.jpeg_quality = 75;
  return e;
}

double AutoExposure::step(double dt_s, std::mt19937& rng) {
  if (dt_s > 0.0) {
    // Scene steps: Poisson at scene_step_rate_hz.
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    if (u01(rng) < 1.0 - std::exp(-p_.scene_step_rate_hz * dt_s)) {
      std::normal_distribution<double> size(0.0, p_.scene_step_sigma_stops);
      scene_step(size(rng));
    }
    gain_stops_ += (scene_stops_ - gain_stops_) * (1.0 - std::exp(-dt_s / p_.gain_tau_s));
    gain_quantised_stops_ = std::round(gain_stops_ / p_.gain_step_stops) * p_.gain_step_stops;
  }
  return std::exp2(scene_stops_ - gain_quantised_stops_);
}

void AutoExposure::scene_step(double stops) {
  scene_stops_ = std::clamp(scene_stops_ + stops, -p_.max_scene_stops, p_.max_scene_stops);
  ++scene_steps_;
}

ImageCameras::ImageCameras(const Config& cfg, const SimWorld& world, std::uint64_t seed)
    : cfg_(cfg),
      world_(world),
      rng_(static_cast<std::mt19937::result_type>(seed * 7919u + 17u)),
      effects_rng_(static_cast<std::mt19937::result_type>(seed ^ kEffectsSeedXor)) {
  // The world's sensing parameters: latency, drops and the exposure (camera_exposure_s).
  effects_on_ = world.scenario().world.image_effects;
  params_ = sensing_for_world(SimParameters{}.cameras, cfg.camera_exposure_s, effects_on_);
  if (effects_on_) effects_ = realistic_camera_effects();
  for (const CameraConfig& c : cfg.cameras) {
    renderers_.emplace_back(c, cfg.tags.family);
    X_body_cam_.push_back(c.X_body_cam());
    lighting_.push_back(1.0);
    exposure_.emplace_back();
    t_last_frame_s_.push_back(-1.0);
  }
  last_frame_.resize(cfg.cameras.size());
  schedule_.emplace(cfg.cameras.size(),
                    FrameTiming{cfg.rate_hz, params_.latency_s, params_.camera_latency_spread_s,
                                params_.frame_jitter_s},
                    rng_);
}

bool ImageCameras::camera_failed(int camera, double t_s) const {
  for (const Event& e : world_.scenario().events)
    if (e.type == EventType::kCameraFail && e.camera == camera && e.active(t_s)) return true;
  return false;
}

bool ImageCameras::camera_frozen(int camera, double t_s) const {
  for (const Event& e : world_.scenario().events)
    if (e.type == EventType::kCameraFreeze && e.camera == camera && e.active(t_s)) return true;
  return false;
}

bool ImageCameras::tag_hidden(int tag_id, int leg, double t_s) const {
  for (const Event& e : world_.scenario().events) {
    if (e.type != EventType::kHideTags || !e.active(t_s)) continue;
    if (std::find(e.tag_ids.begin(), e.tag_ids.end(), tag_id) != e.tag_ids.end()) return true;
    if (e.leg == LegSelect::kBoth) return true;
    if (e.leg == LegSelect::kLeft && leg == 0) return true;
    if (e.leg == LegSelect::kRight && leg == 1) return true;
  }
  return false;
}

void ImageCameras::read(double t_s, const SceneHistory& history, std::vector<CameraFrame>& frames) {
  frames.clear();
  if (history.empty()) return;
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::normal_distribution<double> drift(0.0, 0.004);
  int cam = 0;
  double t_capture_s = 0.0;
  n_jobs_ = 0;
  std::vector<bool> has_frame(cfg_.cameras.size());
  for (std::size_t i = 0; i < has_frame.size(); ++i)
    has_frame[i] = last_frame_[i].camera == static_cast<int>(i);
  while (schedule_->next_due(t_s, rng_, cam, t_capture_s)) {
    const auto i = static_cast<std::size_t>(cam);
    const SceneSnapshot& scene = history.at_or_before(t_capture_s);
    const SceneSnapshot& earlier = history.before(scene);
    lighting_[i] = std::clamp(lighting_[i] + drift(rng_), 0.7, 1.2);
    double brightness = 1.0;
    if (effects_on_) {
      const double dt_s = t_last_frame_s_[i] < 0.0 ? 0.0 : scene.t_s - t_last_frame_s_[i];
      t_last_frame_s_[i] = scene.t_s;
      brightness = exposure_[i].step(dt_s, effects_rng_);
    }
    if (camera_failed(cam, scene.t_s)) continue;
    if (u01(rng_) < params_.drop_rate) continue;
    if (camera_frozen(cam, scene.t_s) && has_frame[i]) {
      // The same image as the camera's last frame, its old capture time (filled in once the
      // frames are rendered).
      CameraFrame frozen;
      frozen.camera = -1 - cam;
      frames.push_back(std::move(frozen));
      continue;
    }
    const Pose3 X_world_cam = scene.X_world_body * X_body_cam_[i];
    const Pose3 X_cam_world = X_world_cam.inverse();
    const Pose3 X_cam_world_before = (earlier.X_world_body * X_body_cam_[i]).inverse();
    const CameraConfig& c = cfg_.cameras[i];
    // Rendered after the loop, the cameras in parallel (render_jobs): the scene as this camera
    // sees it goes straight into the frame's job.
    RenderJob& job = next_job();
    // Each tag is blurred by its own image motion (its calf's and the camera's), as in the
    // geometric mode.
    job.tags.clear();
    for (int k = 0; k < scene.n_tags; ++k) {
      const SceneTag& st = scene.tags[static_cast<std::size_t>(k)];
      if (tag_hidden(st.id, st.leg, scene.t_s)) continue;
      RenderTag rt{st.X_world_tag, st.id, cfg_.tags.size_m};
      rt.blur_px =
          tag_blur_px(c, X_body_cam_[i], scene, earlier, k, params_.exposure_s, &rt.blur_angle_rad);
      job.tags.push_back(rt);
    }
    job.cylinders.clear();
    for (int k = 0; k < scene.n_calves; ++k) {
      const SceneCalf& cf = scene.calves[static_cast<std::size_t>(k)];
      RenderCylinder cyl{cf.p_world_a, cf.p_world_b, cf.radius_m + kTrouserExtraRadiusM,
                         kTrouserGray};
      if (effects_on_ && k < earlier.n_calves) {
        // Blurred by its own motion (and the camera's): the image motion of its axis's
        // midpoint during the exposure.
        const SceneCalf& before = earlier.calves[static_cast<std::size_t>(k)];
        cyl.blur_px =
            image_blur_px(c, X_cam_world * (0.5 * (cf.p_world_a + cf.p_world_b)),
                          X_cam_world_before * (0.5 * (before.p_world_a + before.p_world_b)),
                          scene.t_s - earlier.t_s, params_.exposure_s, &cyl.blur_angle_rad);
      }
      job.cylinders.push_back(cyl);
    }
    // The background (static in the world, about 1.5 m away along the optical axis) is
    // blurred by the camera's own motion.
    RenderSettings settings;
    settings.lighting_gain = lighting_[i];
    settings.noise_sigma = kImageNoiseSigma;
    if (effects_on_) {
      // The scene's brightness over the auto gain's; the sensor noise follows the gain.
      settings.lighting_gain = lighting_[i] * brightness;
      settings.effects = effects_;
      settings.effects.analog_gain =
          effects_.analog_gain * std::exp2(-exposure_[i].gain_reduction_stops());
    }
    const Vec3 p_world_background = X_world_cam * Vec3(0.0, 0.0, kBackgroundDistanceM);
    double blur_angle = 0.0;
    const double blur_px =
        image_blur_px(c, X_cam_world * p_world_background, X_cam_world_before * p_world_background,
                      scene.t_s - earlier.t_s, params_.exposure_s, &blur_angle);
    settings.motion_blur_px = blur_px;
    settings.motion_blur_angle_rad = blur_angle;
    CameraFrame frame;
    frame.camera = cam;
    frame.t_capture_s = scene.t_s;
    frame.has_image = true;
    // Each frame's randomness from generators of its own, seeded here in capture order, so the
    // frames do not depend on the threads.
    job.frame_index = frames.size();
    job.camera = cam;
    job.X_cam_world = X_cam_world;
    job.settings = settings;
    job.seed = rng_();
    job.effects_seed = effects_on_ ? effects_rng_() : 0u;
    has_frame[i] = true;
    frames.push_back(std::move(frame));
  }
  render_jobs(frames);
}

ImageCameras::RenderJob& ImageCameras::next_job() {
  if (n_jobs_ == jobs_.size()) jobs_.emplace_back();
  return jobs_[n_jobs_++];
}

void ImageCameras::render_jobs(std::vector<CameraFrame>& frames) {
  // One task per camera (a Renderer caches its textures: one thread each), its frames in
  // capture order.
  std::vector<int> cameras;
  for (std::size_t j = 0; j < n_jobs_; ++j) {
    if (std::find(cameras.begin(), cameras.end(), jobs_[j].camera) == cameras.end())
      cameras.push_back(jobs_[j].camera);
  }
  cv::parallel_for_(cv::Range(0, static_cast<int>(cameras.size())), [&](const cv::Range& r) {
    for (int k = r.start; k < r.end; ++k) {
      for (std::size_t j = 0; j < n_jobs_; ++j) {
        RenderJob& job = jobs_[j];
        if (job.camera != cameras[static_cast<std::size_t>(k)]) continue;
        std::mt19937 rng(job.seed);
        std::mt19937 effects_rng(job.effects_seed);
        frames[job.frame_index].image = renderers_[static_cast<std::size_t>(job.camera)].render(
            job.X_cam_world, job.tags, job.cylinders, job.settings, rng,
            effects_on_ ? &effects_rng : nullptr);
      }
    }
  });
  // In capture order: each rendered frame is its camera's last; a frozen camera's frame is a
  // copy of it (the image shared, not copied).
  for (CameraFrame& f : frames) {
    if (f.camera >= 0) {
      last_frame_[static_cast<std::size_t>(f.camera)] = f;
    } else {
      f = last_frame_[static_cast<std::size_t>(-1 - f.camera)];
    }
  }
}

}  // namespace canefollow::sim
