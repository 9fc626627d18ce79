// Per-tag pose with OpenCV (spec/system.md section 3, item 1).
#include "canefollow/perception/pose.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>

#include "canefollow/perception/opencv_camera.hpp"

namespace canefollow {

cv::Mat camera_matrix(const CameraConfig& camera) {
  cv::Mat k = cv::Mat::eye(3, 3, CV_64F);
  k.at<double>(0, 0) = camera.fx;
  k.at<double>(1, 1) = camera.fy;
  k.at<double>(0, 2) = camera.cx;
  k.at<double>(1, 2) = camera.cy;
  return k;
}

cv::Mat distortion_coeffs(const CameraConfig& camera) {
  cv::Mat d(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) d.at<double>(0, i) = camera.distortion[static_cast<size_t>(i)];
  return d;
}

namespace {

// Enough iterations that undistortion inverts OpenCV's distortion model to ~1e-12 for the
// moderate distortion of real lenses (the default of 5 iterations leaves ~1e-4 px).
const cv::TermCriteria kUndistortCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100,
                                          1e-14);

Pose3 pose_from_rvec_tvec(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat r_cv;
  cv::Rodrigues(rvec, r_cv);
  Pose3 X = Pose3::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) X.linear()(i, j) = r_cv.at<double>(i, j);
    X.translation()(i) = tvec.at<double>(i);
  }
  return X;
}

// RMS over the corners of the Euclidean reprojection error in raw (distorted) pixels.
double rms_reprojection_px(const std::vector<cv::Point3d>& object, const cv::Mat& rvec,
                           const cv::Mat& tvec, const cv::Mat& k, const cv::Mat& d,
                           const std::array<Vec2, 4>& corners_px) {
  std::vector<cv::Point2d> projected;
  cv::projectPoints(object, rvec, tvec, k, d, projected);
  double sum_sq = 0.0;
  for (size_t i = 0; i < projected.size(); ++i) {
    const double dx = projected[i].x - corners_px[i].x();
    const double dy = projected[i].y - corners_px[i].y();
    sum_sq += dx * dx + dy * dy;
  }
  return std::sqrt(sum_sq / static_cast<double>(projected.size()));
}

}  // namespace

std::array<Vec3, 4> tag_object_corners(double tag_size_m) {
  const double h = 0.5 * tag_size_m;
  // The AprilTag library's order (apriltag_pose.c) and SOLVEPNP_IPPE_SQUARE's required order.
  return {Vec3(-h, h, 0.0), Vec3(h, h, 0.0), Vec3(h, -h, 0.0), Vec3(-h, -h, 0.0)};
}

std::vector<Vec2> undistort_to_normalized(const std::vector<Vec2>& pixels,
                                          const CameraConfig& camera) {
  std::vector<Vec2> out;
  if (pixels.empty()) return out;
  std::vector<cv::Point2d> src;
  src.reserve(pixels.size());
  for (const Vec2& p : pixels) src.emplace_back(p.x(), p.y());
  std::vector<cv::Point2d> dst;
  cv::undistortPoints(src, dst, camera_matrix(camera), distortion_coeffs(camera), cv::noArray(),
                      cv::noArray(), kUndistortCriteria);
  out.reserve(dst.size());
  for (const cv::Point2d& q : dst) out.emplace_back(q.x, q.y);
  return out;
}

std::vector<Vec2> project_to_pixels(const std::vector<Vec3>& p_cam_points,
                                    const CameraConfig& camera) {
  std::vector<Vec2> out(p_cam_points.size(), Vec2(kNan, kNan));
  std::vector<cv::Point3d> front;
  std::vector<size_t> index;
  for (size_t i = 0; i < p_cam_points.size(); ++i) {
    const Vec3& p = p_cam_points[i];
    if (p.z() > 0.0 && p.allFinite()) {
      front.emplace_back(p.x(), p.y(), p.z());
      index.push_back(i);
    }
  }
  if (front.empty()) return out;
  std::vector<cv::Point2d> projected;
  const cv::Mat zero = cv::Mat::zeros(3, 1, CV_64F);
  cv::projectPoints(front, zero, zero, camera_matrix(camera), distortion_coeffs(camera), projected);
  for (size_t i = 0; i < index.size(); ++i) out[index[i]] = Vec2(projected[i].x, projected[i].y);
  return out;
}

TagPose solve_tag_pose(const TagDetection& detection, const CameraConfig& camera,
                       double tag_size_m) {
  TagPose result;
  result.detection = detection;
  if (!(tag_size_m > 0.0)) return result;
  for (const Vec2& c : detection.corners_px) {
    if (!c.allFinite()) return result;
  }

  const std::array<Vec3, 4> corners_tag = tag_object_corners(tag_size_m);
  std::vector<cv::Point3d> object;
  for (const Vec3& p : corners_tag) object.emplace_back(p.x(), p.y(), p.z());

  const cv::Mat k = camera_matrix(camera);
  const cv::Mat d = distortion_coeffs(camera);
  std::vector<cv::Point2d> raw;
  for (const Vec2& c : detection.corners_px) raw.emplace_back(c.x(), c.y());
  std::vector<cv::Point2d> normalized;
  cv::undistortPoints(raw, normalized, k, d, cv::noArray(), cv::noArray(), kUndistortCriteria);

  std::vector<cv::Mat> rvecs;
  std::vector<cv::Mat> tvecs;
  int n = 0;
  try {
    n = cv::solvePnPGeneric(object, normalized, cv::Mat::eye(3, 3, CV_64F), cv::noArray(), rvecs,
                            tvecs, false, cv::SOLVEPNP_IPPE_SQUARE);
  } catch (const cv::Exception&) {
    return result;  // degenerate corners: "not solved", never a zero pose
  }
  n = std::min(n, 2);
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<size_t>(i);
    TagPoseSolution& s = result.solutions[static_cast<size_t>(result.n_solutions)];
    s.X_cam_tag = pose_from_rvec_tvec(rvecs[ui], tvecs[ui]);
    s.reproj_err_px = rms_reprojection_px(object, rvecs[ui], tvecs[ui], k, d, detection.corners_px);
    if (!s.X_cam_tag.matrix().allFinite() || !std::isfinite(s.reproj_err_px)) continue;
    ++result.n_solutions;
  }
  if (result.n_solutions == 2 &&
      result.solutions[1].reproj_err_px < result.solutions[0].reproj_err_px) {
    std::swap(result.solutions[0], result.solutions[1]);
  }
  return result;
}

}  // namespace canefollow
