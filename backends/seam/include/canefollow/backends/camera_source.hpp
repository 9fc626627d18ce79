#pragma once
// The camera half of the seam (spec/simulation.md, "One loop, two backends"): the frames
// captured since the last call, as images (real cameras, the image-mode renderer) or as
// detections already in pixels (geometric simulation, replay).
#include <limits>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "canefollow/perception/types.hpp"

namespace canefollow {

/// One camera's output for one tick. Pixels are raw (distorted).
struct CameraFrame {
  int camera = -1;
  double t_capture_s = 0.0;
  bool has_image = false;
  cv::Mat image;                         // 8-bit grayscale when has_image
  std::vector<TagDetection> detections;  // when !has_image
  // When the frame reached the host's side (the capture thread had it decoded), on the loop's
  // clock; NaN: when the loop read it (the simulator's cameras).
  double t_arrival_s = std::numeric_limits<double>::quiet_NaN();
};

/// The cameras: all frames captured since the last call.
class CameraSource {
 public:
  virtual ~CameraSource() = default;
  /// Fills `frames` with the frames available at `t_s` (clears it first). Returns false
  /// when the source has ended (recordings) or failed.
  virtual bool read(double t_s, std::vector<CameraFrame>& frames) = 0;
};

}  // namespace canefollow
