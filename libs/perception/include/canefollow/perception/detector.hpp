#pragma once
// AprilTag 3 detector (spec/system.md section 3, item 1): the C library behind RAII.
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "canefollow/config/config.hpp"
#include "canefollow/perception/types.hpp"

namespace canefollow {

/// The AprilTag library puts pixel centres at half-integer coordinates (pixel i spans
/// [i, i + 1]); OpenCV, the camera config (cx = 319.5 for a 640 px wide image) and the pose
/// solve put them at integers. Detector::detect subtracts this offset so its corners and
/// centres are in OpenCV's convention; the library's own numbers are those plus 0.5.
/// (Measured: tags warped onto known sub-pixel quads come back +0.500 px in x and y with
/// refine_edges on.)
inline constexpr double kAprilTagPixelOffset = 0.5;

/// The tag families Debian's libapriltag 3.3 ships, in a fixed order.
const std::vector<std::string>& available_tag_families();

/// Throws std::invalid_argument naming the family and the allowed names unless `family` is
/// one of available_tag_families().
void check_tag_family(const std::string& family);

/// Throws std::invalid_argument naming the field, the value and the allowed range for any
/// out-of-range DetectorConfig field.
void check_detector_config(const DetectorConfig& config);

/// A tag's bitmap as the library draws it (apriltag_to_image): one pixel per bit cell,
/// 0 black / 255 white, total_width x total_width including the outer white border. The
/// tag's detected corners are the corners of the central width_at_border x width_at_border
/// cells (the black square whose edge is the library's `tagsize`).
struct TagBitmap {
  cv::Mat cells;  // CV_8UC1, total_width x total_width
  int width_at_border = 0;
  int total_width = 0;
};

/// The bitmap of tag `id` of `family`. Throws std::invalid_argument for an unknown family or
/// an id outside [0, number of codes).
TagBitmap tag_bitmap(const std::string& family, int id);

/// Whether Detector::detect looks at an image of this size with this quad decimation: at
/// least kMinDecimatedImagePx (config.hpp) on each side after decimation. A smaller image
/// has no detections (the library itself would read out of bounds on it).
bool detector_accepts_size(int width_px, int height_px, double decimate);

/// Number of codes (valid ids) in a family.
int tag_family_size(const std::string& family);

class Detector {
 public:
  /// Throws std::invalid_argument for an unknown family or an invalid config.
  explicit Detector(const std::string& family = "tag36h11", const DetectorConfig& config = {});
  ~Detector();
  Detector(Detector&&) noexcept;
  Detector& operator=(Detector&&) noexcept;
  Detector(const Detector&) = delete;
  Detector& operator=(const Detector&) = delete;

  /// Detects the tags in an 8-bit single-channel image. Detections with more corrected bits
  /// than config.max_hamming or a decision margin below config.min_decision_margin are
  /// dropped. Corners are in the library's order, in OpenCV's pixel convention (see
  /// kAprilTagPixelOffset). An image too small for the decimation (detector_accepts_size)
  /// has no detections. Throws std::invalid_argument for an empty or non-CV_8UC1 image.
  std::vector<TagDetection> detect(const cv::Mat& gray8, int camera_index);

  const std::string& family() const;
  const DetectorConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace canefollow
