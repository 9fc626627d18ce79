#pragma once
// What perception hands to fusion: tag detections in image pixels and their poses.
#include <array>

#include "canefollow/geometry/geometry.hpp"

namespace canefollow {

/// One tag seen by one camera, as the AprilTag library reports it. Corners are in the raw
/// (distorted) image in pixels, in the library's order (counter-clockwise in the image
/// starting bottom-left of the tag as printed: (-1, 1), (1, 1), (1, -1), (-1, -1) in the
/// tag's own x-right, y-down coordinates). Pixel centres are at integer coordinates (OpenCV's
/// convention, as the camera intrinsics); the AprilTag library's own numbers are 0.5 larger
/// (see kAprilTagPixelOffset in detector.hpp).
struct TagDetection {
  int camera = -1;  // index into Config::cameras
  int tag_id = -1;
  std::array<Vec2, 4> corners_px{};
  Vec2 center_px = Vec2::Zero();
  int hamming = 0;
  double decision_margin = 0.0;
};

/// One solution of the planar pose problem: the tag's pose in the camera and its RMS
/// reprojection error.
struct TagPoseSolution {
  Pose3 X_cam_tag = Pose3::Identity();
  double reproj_err_px = 0.0;
};

/// Both solutions of IPPE-square for one detection, best first (solutions[0] has the lower
/// reprojection error). n_solutions is 0 when the solve failed, else 1 or 2.
struct TagPose {
  TagDetection detection;
  std::array<TagPoseSolution, 2> solutions{};
  int n_solutions = 0;
};

}  // namespace canefollow
