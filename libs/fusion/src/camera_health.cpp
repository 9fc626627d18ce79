#include "canefollow/fusion/camera_health.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "canefollow/fusion/tag_to_leg.hpp"
#include "canefollow/geometry/expects.hpp"

namespace canefollow {

const char* to_string(CameraHealthKind kind) noexcept {
  switch (kind) {
    case CameraHealthKind::kNoFrames:
      return "no_frames";
    case CameraHealthKind::kNoTags:
      return "no_tags";
  }
  return "?";
}

CameraHealthMonitor::CameraHealthMonitor(const Config& config) : cfg_(config.health) {
  // The parameter table's ranges of health.* and cameras[].* (validate()).
  CF_EXPECTS(cfg_.frame_timeout_s > 0.0 && cfg_.no_tags_timeout_s > 0.0 && cfg_.leg_recent_s > 0.0,
             "health timeouts > 0");
  CF_EXPECTS(cfg_.max_range_m > 0.0 && cfg_.max_view_angle_deg > 0.0,
             "health.max_range_m, health.max_view_angle_deg > 0");
  cos_max_view_ = std::cos(deg_to_rad(cfg_.max_view_angle_deg));
  for (int slot = 0; slot < 2; ++slot) {
    // The tag's z axis points into the tag (AprilTag convention): its face looks along -z.
    const Pose3 X_leg_tag =
        X_tag_leg(slot == 0 ? TagSlot::kFirst : TagSlot::kSecond, config.side == Side::kLeft,
                  config.person.calf_radius_m, config.attachment.l_t_m, config.attachment.d_t_m)
            .inverse();
    p_leg_tag_[static_cast<std::size_t>(slot)] = X_leg_tag.translation();
    n_leg_tag_[static_cast<std::size_t>(slot)] = -X_leg_tag.linear().col(2);
  }
  for (const CameraConfig& c : config.cameras) {
    CF_EXPECTS(c.width > 0 && c.height > 0 && c.fx > 0.0 && c.fy > 0.0,
               "cameras[]: image size and focal lengths > 0");
    Camera cam;
    cam.name = c.name;
    cam.X_cam_body = c.X_body_cam().inverse();
    cam.p_body_cam = c.X_body_cam().translation();
    cam.fx = c.fx;
    cam.fy = c.fy;
    cam.cx = c.cx;
    cam.cy = c.cy;
    cam.distortion = c.distortion;
    cam.width = c.width;
    cam.height = c.height;
    // Twice the squared normalised radius of the image corners: the image lies well inside,
    // and a point far outside the field of view is not folded into the image by a barrel
    // distortion polynomial that turns back at large radii.
    const double hx = std::max(c.cx, c.width - 1 - c.cx) / c.fx;
    const double hy = std::max(c.cy, c.height - 1 - c.cy) / c.fy;
    cam.max_r2 = 2.0 * (hx * hx + hy * hy);
    cams_.push_back(cam);
  }
  timers_.resize(cams_.size());
  status_.resize(cams_.size());
  events_.reserve(2 * cams_.size());
}

const std::string& CameraHealthMonitor::camera_name(int camera) const {
  static const std::string kUnknown = "?";
  if (camera < 0 || static_cast<std::size_t>(camera) >= cams_.size()) return kUnknown;
  return cams_[static_cast<std::size_t>(camera)].name;
}

void CameraHealthMonitor::add_frame(int camera, int detections) noexcept {
  if (camera < 0 || static_cast<std::size_t>(camera) >= cams_.size()) return;
  Timers& tm = timers_[static_cast<std::size_t>(camera)];
  tm.frame_this_tick = true;
  tm.detections_this_tick += std::max(0, detections);
}

bool CameraHealthMonitor::in_view(int camera, const Vec3& p_body) const noexcept {
  if (camera < 0 || static_cast<std::size_t>(camera) >= cams_.size() || !p_body.allFinite())
    return false;
  const Camera& c = cams_[static_cast<std::size_t>(camera)];
  const Vec3 p = c.X_cam_body * p_body;
  if (p.z() <= 0.0 || p.norm() > cfg_.max_range_m) return false;
  // OpenCV's model: normalised coordinates, radial k1 k2 k3 and tangential p1 p2.
  const double x = p.x() / p.z();
  const double y = p.y() / p.z();
  const double r2 = x * x + y * y;
  if (r2 > c.max_r2) return false;
  const auto& d = c.distortion;
  const double radial = 1.0 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
  const double xd = x * radial + 2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x);
  const double yd = y * radial + d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y;
  const double u = c.fx * xd + c.cx;
  const double v = c.fy * yd + c.cy;
  const double m = cfg_.view_margin_px;
  return u >= m && u <= c.width - 1.0 - m && v >= m && v <= c.height - 1.0 - m;
}

bool CameraHealthMonitor::sees_leg(int camera, const LegObservation& leg) const noexcept {
  if (camera < 0 || static_cast<std::size_t>(camera) >= cams_.size() || !leg.p_body.allFinite() ||
      !std::isfinite(leg.yaw_rad))
    return false;
  const Mat3 R_body_leg = rotation_z(leg.yaw_rad);
  const Vec3& p_body_cam = cams_[static_cast<std::size_t>(camera)].p_body_cam;
  for (std::size_t slot = 0; slot < 2; ++slot) {
    const Vec3 p_body_tag = leg.p_body + R_body_leg * p_leg_tag_[slot];
    const Vec3 to_camera = (p_body_cam - p_body_tag).normalized();
    if ((R_body_leg * n_leg_tag_[slot]).dot(to_camera) >= cos_max_view_ &&
        in_view(camera, p_body_tag))
      return true;
  }
  return false;
}

std::span<const CameraHealthEvent> CameraHealthMonitor::update(
    double t_s, std::span<const LegObservation> legs) noexcept {
  events_.clear();
  if (!started_) {
    // Every timer starts at the first tick: a camera silent from the start is timed from it.
    for (Timers& tm : timers_) {
      tm.t_last_frame_s = t_s;
      tm.t_last_tags_s = t_s;
      tm.t_last_in_view_s = t_s;
    }
    t_prev_s_ = t_s;
    started_ = true;
  }
  const double dt_s = std::max(0.0, t_s - t_prev_s_);
  t_prev_s_ = t_s;

  // The legs that count: detected by some camera within leg_recent_s (a leg held at its last
  // place after the person has gone says nothing about any camera).
  std::array<const LegObservation*, kMaxLegs> recent{};
  for (std::size_t k = 0; k < kMaxLegs && k < legs.size(); ++k) {
    if (legs[k].detected) {
      t_leg_detected_s_[k] = t_s;
      leg_ever_detected_[k] = true;
    }
    if (leg_ever_detected_[k] && t_s - t_leg_detected_s_[k] <= cfg_.leg_recent_s + 1e-9 &&
        legs[k].p_body.allFinite())
      recent[k] = &legs[k];
  }

  for (std::size_t i = 0; i < cams_.size(); ++i) {
    Timers& tm = timers_[i];
    CameraHealthStatus& st = status_[i];
    const int cam = static_cast<int>(i);

    // Frames.
    if (tm.frame_this_tick) {
      ++st.frames;
      st.detections += tm.detections_this_tick;
      if (!st.frames_ok) {
        events_.push_back({t_s, cam, CameraHealthKind::kNoFrames, true, t_s - tm.t_last_frame_s});
        st.frames_ok = true;
      }
      tm.t_last_frame_s = t_s;
    } else if (st.frames_ok && t_s - tm.t_last_frame_s >= cfg_.frame_timeout_s - 1e-9) {
      events_.push_back({t_s, cam, CameraHealthKind::kNoFrames, false, t_s - tm.t_last_frame_s});
      st.frames_ok = false;
    }

    // Tags while a leg is in view.
    st.leg_in_view = false;
    for (const LegObservation* leg : recent)
      if (leg != nullptr && sees_leg(cam, *leg)) st.leg_in_view = true;
    if (st.leg_in_view) ++st.ticks_leg_in_view;
    if (tm.detections_this_tick > 0) {
      if (!st.tags_ok) {
        events_.push_back({t_s, cam, CameraHealthKind::kNoTags, true, t_s - tm.t_last_tags_s});
        st.tags_ok = true;
      }
      tm.t_last_tags_s = t_s;
      tm.no_tags_in_view_s = 0.0;
    } else if (st.frames_ok) {
      // A camera without frames is the frame fault's alone. The time in view accumulates over
      // a leg's passes in and out of the field of view (a walking leg crosses its edge), and
      // is forgotten after no_tags_timeout_s with no leg in view.
      if (st.leg_in_view) {
        tm.no_tags_in_view_s += dt_s;
        tm.t_last_in_view_s = t_s;
      } else if (t_s - tm.t_last_in_view_s >= cfg_.no_tags_timeout_s) {
        tm.no_tags_in_view_s = 0.0;
      }
      if (st.tags_ok && tm.no_tags_in_view_s >= cfg_.no_tags_timeout_s - 1e-9) {
        events_.push_back({t_s, cam, CameraHealthKind::kNoTags, false, tm.no_tags_in_view_s});
        st.tags_ok = false;
      }
    }
    tm.frame_this_tick = false;
    tm.detections_this_tick = 0;
  }
  return events_;
}

std::string describe(const CameraHealthEvent& e, const std::string& camera_name) {
  char buf[160];
  const char* name = camera_name.c_str();
  if (e.kind == CameraHealthKind::kNoFrames) {
    if (e.recovered) {
      std::snprintf(buf, sizeof buf, "camera %d (%s): recovered, frames again after %.2f s",
                    e.camera, name, e.duration_s);
    } else {
      std::snprintf(buf, sizeof buf, "camera %d (%s): no frame for %.2f s", e.camera, name,
                    e.duration_s);
    }
  } else if (e.recovered) {
    std::snprintf(buf, sizeof buf, "camera %d (%s): recovered, tags again after %.2f s", e.camera,
                  name, e.duration_s);
  } else {
    std::snprintf(buf, sizeof buf, "camera %d (%s): no tags for %.2f s while a leg is in its view",
                  e.camera, name, e.duration_s);
  }
  return buf;
}

}  // namespace canefollow
