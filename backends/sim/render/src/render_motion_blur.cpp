// Linear motion blur of the renderer: a line kernel, and the smeared coverage of a convex
// polygon.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "render_internal.hpp"

namespace canefollow::sim::render_detail {

cv::Mat line_kernel(double length_px, double angle_rad) {
  const int len = static_cast<int>(std::ceil(length_px));
  const int ksize = 2 * (len / 2) + 1;
  cv::Mat kernel = cv::Mat::zeros(ksize, ksize, CV_32F);
  const double c = 0.5 * (ksize - 1);
  const double dx = std::cos(angle_rad);
  const double dy = std::sin(angle_rad);
  const int steps = 4 * ksize;
  for (int i = 0; i <= steps; ++i) {
    const double t = (static_cast<double>(i) / steps - 0.5) * length_px;
    const int kx = std::clamp(static_cast<int>(std::lround(c + t * dx)), 0, ksize - 1);
    const int ky = std::clamp(static_cast<int>(std::lround(c + t * dy)), 0, ksize - 1);
    kernel.at<float>(ky, kx) += 1.0f;
  }
  kernel /= cv::sum(kernel)[0];
  return kernel;
}

cv::Mat smeared_coverage(const std::vector<cv::Point>& hull, const cv::Rect& box, double length_px,
                         double angle_rad) {
  const double c = std::cos(angle_rad);
  const double s = std::sin(angle_rad);
  const double cx = box.x + 0.5 * (box.width - 1);
  const double cy = box.y + 0.5 * (box.height - 1);
  // The box's bounding rectangle in the rotated frame, widened by the smear along x.
  const int side_x =
      static_cast<int>(std::ceil(std::abs(c) * box.width + std::abs(s) * box.height + length_px)) +
      4;
  const int side_y =
      static_cast<int>(std::ceil(std::abs(s) * box.width + std::abs(c) * box.height)) + 4;
  const double half = 0.5 * (side_x - 1);
  const double half_y = 0.5 * (side_y - 1);
  // Canvas -> rotated frame: r = R(-angle) (p - centre) + (half, half_y).
  constexpr int kShift = 4;  // sub-pixel vertices (1/16 px)
  std::vector<cv::Point> rotated;
  rotated.reserve(hull.size());
  for (const cv::Point& p : hull) {
    const double dx = p.x - cx;
    const double dy = p.y - cy;
    rotated.emplace_back(cvRound((c * dx + s * dy + half) * (1 << kShift)),
                         cvRound((-s * dx + c * dy + half_y) * (1 << kShift)));
  }
  cv::Mat frame = cv::Mat::zeros(side_y, side_x, CV_8UC1);
  cv::fillConvexPoly(frame, rotated, cv::Scalar::all(255), cv::LINE_AA, kShift);
  const int len = std::max(1, static_cast<int>(std::lround(length_px)));
  cv::blur(frame, frame, cv::Size(len, 1), cv::Point(-1, -1), cv::BORDER_CONSTANT);
  // Box pixel (u, v) -> rotated frame (the inverse map warpAffine samples).
  const cv::Matx23d box_to_frame(c, s, c * (box.x - cx) + s * (box.y - cy) + half, -s, c,
                                 -s * (box.x - cx) + c * (box.y - cy) + half_y);
  cv::Mat out;
  cv::warpAffine(frame, out, box_to_frame, box.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return out;
}

}  // namespace canefollow::sim::render_detail
