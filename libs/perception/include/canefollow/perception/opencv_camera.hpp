#pragma once
// The camera's OpenCV model (intrinsic matrix and distortion vector) from its config.
#include <opencv2/core.hpp>

#include "canefollow/config/config.hpp"

namespace canefollow {

/// 3x3 CV_64F intrinsic matrix [fx 0 cx; 0 fy cy; 0 0 1].
cv::Mat camera_matrix(const CameraConfig& camera);

/// 1x5 CV_64F distortion vector [k1, k2, p1, p2, k3].
cv::Mat distortion_coeffs(const CameraConfig& camera);

}  // namespace canefollow
