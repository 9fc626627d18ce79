#include "canefollow/sim/path.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace canefollow::sim {

Path::Path(std::vector<PathSegment> segments, const Pose2& start) : segments_(std::move(segments)) {
  if (segments_.empty()) throw std::invalid_argument("path.segments: at least one segment");
  Start st{Vec2(start.x, start.y), start.theta, 0.0};
  double s = 0.0;
  for (std::size_t i = 0; i < segments_.size(); ++i) {
    PathSegment& seg = segments_[i];
    if (seg.type == PathSegment::Type::kArc) {
      if (!(seg.radius_m > 0.0) || !(std::abs(seg.angle_rad) > 0.0)) {
        throw std::invalid_argument("path.segments[" + std::to_string(i) +
                                    "]: an arc needs radius_m > 0 and angle_deg != 0");
      }
      seg.length_m = seg.radius_m * std::abs(seg.angle_rad);
    }
    if (!(seg.length_m > 0.0)) {
      throw std::invalid_argument("path.segments[" + std::to_string(i) + "].length_m: must be > 0");
    }
    starts_.push_back(st);
    start_s_.push_back(s);
    const PathPoint end = on_segment(static_cast<int>(i), seg.length_m);
    st = Start{end.p_world_m, end.heading_rad, end.z_m};
    s += seg.length_m;
  }
  total_m_ = s;
}

PathPoint Path::on_segment(int i, double ds) const {
  const PathSegment& seg = segments_[static_cast<std::size_t>(i)];
  const Start& st = starts_[static_cast<std::size_t>(i)];
  PathPoint out;
  out.segment = i;
  out.grade = seg.grade;
  out.z_m = st.z + seg.grade * ds;
  const Vec2 t(std::cos(st.heading), std::sin(st.heading));
  if (seg.type == PathSegment::Type::kLine) {
    out.p_world_m = st.p + ds * t;
    out.heading_rad = st.heading;
  } else {
    const double sign = seg.angle_rad > 0.0 ? 1.0 : -1.0;
    const Vec2 n(-t.y(), t.x());  // left normal
    const Vec2 centre = st.p + sign * seg.radius_m * n;
    const double dphi = sign * ds / seg.radius_m;
    const Vec2 r0 = st.p - centre;
    const Vec2 r(std::cos(dphi) * r0.x() - std::sin(dphi) * r0.y(),
                 std::sin(dphi) * r0.x() + std::cos(dphi) * r0.y());
    out.p_world_m = centre + r;
    out.heading_rad = wrap_angle(st.heading + dphi);
  }
  return out;
}

int Path::segment_at(double s_m) const {
  const auto it = std::upper_bound(start_s_.begin(), start_s_.end(), s_m);
  const int i = static_cast<int>(it - start_s_.begin()) - 1;
  return std::clamp(i, 0, static_cast<int>(segments_.size()) - 1);
}

PathPoint Path::at(double s_m) const {
  if (s_m <= 0.0) {
    PathPoint p = on_segment(0, 0.0);
    const Vec2 t(std::cos(p.heading_rad), std::sin(p.heading_rad));
    p.p_world_m += s_m * t;
    p.z_m += s_m * p.grade;
    return p;
  }
  if (s_m >= total_m_) {
    const int last = static_cast<int>(segments_.size()) - 1;
    PathPoint p = on_segment(last, segments_.back().length_m);
    const double extra = s_m - total_m_;
    const Vec2 t(std::cos(p.heading_rad), std::sin(p.heading_rad));
    p.p_world_m += extra * t;
    p.z_m += extra * p.grade;
    return p;
  }
  const int i = segment_at(s_m);
  return on_segment(i, s_m - start_s_[static_cast<std::size_t>(i)]);
}

Vec2 Path::offset_point(double s_m, double left_m) const {
  const PathPoint p = at(s_m);
  return p.p_world_m + left_m * Vec2(-std::sin(p.heading_rad), std::cos(p.heading_rad));
}

double Path::project(const Vec2& q, int& hint) const {
  const int n = static_cast<int>(segments_.size());
  double best_d2 = std::numeric_limits<double>::infinity();
  double best_s = 0.0;
  int best_i = std::clamp(hint, 0, n - 1);
  for (int i = std::max(0, hint - 1); i <= std::min(n - 1, hint + 1); ++i) {
    const PathSegment& seg = segments_[static_cast<std::size_t>(i)];
    const Start& st = starts_[static_cast<std::size_t>(i)];
    const Vec2 t(std::cos(st.heading), std::sin(st.heading));
    double ds = 0.0;
    if (seg.type == PathSegment::Type::kLine) {
      ds = (q - st.p).dot(t);
    } else {
      const double sign = seg.angle_rad > 0.0 ? 1.0 : -1.0;
      const Vec2 nrm(-t.y(), t.x());
      const Vec2 centre = st.p + sign * seg.radius_m * nrm;
      const Vec2 r0 = st.p - centre;
      const Vec2 rq = q - centre;
      const double ang = std::atan2(r0.x() * rq.y() - r0.y() * rq.x(), r0.dot(rq));
      ds = sign * ang * seg.radius_m;
    }
    // The first and last segments extend beyond the ends; inner ones are clamped.
    const double lo = i == 0 ? -1e9 : 0.0;
    const double hi = i == n - 1 ? 1e9 : seg.length_m;
    ds = std::clamp(ds, lo, hi);
    const double s = start_s_[static_cast<std::size_t>(i)] + ds;
    const double d2 = (at(s).p_world_m - q).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best_s = s;
      best_i = i;
    }
  }
  hint = best_i;
  return best_s;
}

}  // namespace canefollow::sim
