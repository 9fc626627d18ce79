#pragma once
// Per-tag pose with OpenCV (spec/system.md section 3, item 1).
#include <vector>

#include "canefollow/config/config.hpp"
#include "canefollow/perception/types.hpp"

namespace canefollow {

/// Undistorts the detection's corners with the camera's OpenCV model (to normalised image
/// coordinates, z = 1) and solves the tag's pose with cv::solvePnPGeneric(SOLVEPNP_IPPE_SQUARE),
/// keeping both solutions of the planar ambiguity with their reprojection errors (in pixels
/// of the raw image), best first. Tag frame: AprilTag convention (x right, y down, z into the
/// tag), origin at the centre; object corners in library order are (-h, h), (h, h), (h, -h),
/// (-h, -h) with h = tag_size_m / 2.
TagPose solve_tag_pose(const TagDetection& detection, const CameraConfig& camera,
                       double tag_size_m);

/// Undistorted normalised coordinates of raw pixels (x/z, y/z in the camera frame).
std::vector<Vec2> undistort_to_normalized(const std::vector<Vec2>& pixels,
                                          const CameraConfig& camera);

/// Projects points given in the camera frame to raw (distorted) pixels with the camera's
/// OpenCV model. Points with z <= 0 give NaN pixels.
std::vector<Vec2> project_to_pixels(const std::vector<Vec3>& p_cam_points,
                                    const CameraConfig& camera);

/// Object-frame corners of a tag of edge `tag_size_m` in the library's corner order.
std::array<Vec3, 4> tag_object_corners(double tag_size_m);

}  // namespace canefollow
