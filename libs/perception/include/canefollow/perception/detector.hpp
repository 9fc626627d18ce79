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

/// The library's own min_white_black_diff (apriltag_detector_create), grey levels: the floor
/// of the noise-derived threshold.
inline constexpr int kLibraryMinWhiteBlackDiff = 5;

/// The white-black threshold per grey level of sensor noise (rms). The library marks a 4x4
/// tile uniform when the range (max - min) of the 12x12 pixels around it (the tile and its
/// neighbours) is below the threshold. The range of 144 independent Gaussian samples is 5.2
/// sigma at its median, 6.8 sigma at 99 % and 7.5 at 99.9 % (200,000 draws), so at 7 sigma
/// nearly every flat, noisy region is uniform rather than broken into clusters. A tag's own
/// contrast (the renderer's 30 vs 225 grey, a printed tag's 100 or more) stays far above it.
inline constexpr double kWhiteBlackDiffPerNoiseGrey = 7.0;

/// The qtp.min_white_black_diff the detector uses: config.min_white_black_diff when set
/// (> 0), otherwise max(kLibraryMinWhiteBlackDiff, round(kWhiteBlackDiffPerNoiseGrey x
/// config.sensor_noise_grey)).
int min_white_black_diff_for(const DetectorConfig& config);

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
  /// `gray8` is never written: when the library would blur its input in place (blur_sigma
  /// != 0 at decimate 1) it gets a copy in a buffer the Detector keeps, allocated on the
  /// first such frame (and again only when the frame's size changes).
  std::vector<TagDetection> detect(const cv::Mat& gray8, int camera_index);

  const std::string& family() const;
  const DetectorConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace canefollow
