#pragma once
// A walking path: named straight lines and circular arcs, each with a grade, joined
// tangentially. Evaluated by arc length s along the centre line the person's pelvis follows.
#include <string>
#include <vector>

#include "canefollow/geometry/geometry.hpp"

namespace canefollow::sim {

struct PathSegment {
  enum class Type { kLine, kArc };
  std::string name;
  Type type = Type::kLine;
  double length_m = 0.0;   // line: its length; arc: filled from radius x |angle|
  double radius_m = 0.0;   // arc only (> 0)
  double angle_rad = 0.0;  // arc only: positive turns left (counter-clockwise)
  double grade = 0.0;      // rise over run (0.04 = 4 %), positive uphill along the path
};

/// A point of the path: horizontal position, height of the ground, heading of the centre
/// line, grade and the segment it lies on.
struct PathPoint {
  Vec2 p_world_m = Vec2::Zero();
  double z_m = 0.0;
  double heading_rad = 0.0;
  double grade = 0.0;
  int segment = 0;
};

class Path {
 public:
  Path() = default;
  /// Throws std::invalid_argument for an empty list or a non-positive length or radius.
  Path(std::vector<PathSegment> segments, const Pose2& start);

  double length_m() const { return total_m_; }
  const std::vector<PathSegment>& segments() const { return segments_; }
  /// Arc length where segment i starts.
  double segment_start_m(int i) const { return start_s_[static_cast<std::size_t>(i)]; }

  /// The point at arc length s; beyond either end the path continues straight along its
  /// end tangent at the end grade (so a person or robot overshooting stays on a ground).
  PathPoint at(double s_m) const;
  /// The point at arc length s offset laterally by `left_m` (positive to the left).
  Vec2 offset_point(double s_m, double left_m) const;
  /// Arc length of the centre-line point closest to `p_world_m`, searched on segment
  /// `hint` and its neighbours (updated to the segment found). Cheap: call every tick.
  double project(const Vec2& p_world_m, int& hint) const;
  /// Index of the segment holding arc length s (clamped to the first and last).
  int segment_at(double s_m) const;

 private:
  struct Start {
    Vec2 p = Vec2::Zero();
    double heading = 0.0;
    double z = 0.0;
  };
  PathPoint on_segment(int i, double ds) const;

  std::vector<PathSegment> segments_;
  std::vector<Start> starts_;
  std::vector<double> start_s_;
  double total_m_ = 0.0;
};

}  // namespace canefollow::sim
