#pragma once
// The solves of `canefollow calibrate` (docs/calibration.md): a camera's intrinsics from
// views of a ChArUco board (OpenCV aruco), a camera's mount X_body_cam from one view of an
// AprilTag board lying at a known pose, and the images of both boards for printing.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "canefollow/config/config.hpp"

namespace canefollow {

/// A ChArUco board: squares_x x squares_y chessboard squares of square_m, an ArUco marker of
/// marker_m in each white square (OpenCV's layout, cv::aruco::CharucoBoard::create).
struct CharucoSpec {
  int squares_x = 7;
  int squares_y = 5;
  double square_m = 0.04;
  double marker_m = 0.03;
  std::string dictionary = "5X5_100";  // cv::aruco::DICT_<this>
};

/// The dictionaries --dictionary accepts (cv::aruco::DICT_*), in a fixed order.
const std::vector<std::string>& charuco_dictionaries();

/// Throws UsageError (commands.hpp) naming the option, the value and what is allowed.
void check_charuco_spec(const CharucoSpec& spec);

/// The board's image, px_per_square pixels per square, no margin (white squares 255).
cv::Mat charuco_board_image(const CharucoSpec& spec, int px_per_square);

struct IntrinsicsResult {
  CameraConfig camera;  // width, height, fx, fy, cx, cy, distortion set; the rest default
  double rms_px = 0.0;  // RMS reprojection error of calibrateCameraCharuco
  int views_used = 0;
  std::vector<std::string> skipped;  // "FILE: why" for views without enough corners
};

/// The fewest views `calibrate intrinsics` solves from.
inline constexpr int kMinCharucoViews = 4;
/// The fewest ChArUco corners a view must show to be used (and not all on one line).
inline constexpr int kMinCharucoCorners = 6;

/// Intrinsics and distortion [k1, k2, p1, p2, k3] from grey views of the board, all of one
/// size; `names` names the views in messages. Throws UsageError when fewer than `min_views`
/// views show the board (naming each view skipped and why) or the sizes differ.
IntrinsicsResult calibrate_charuco(const CharucoSpec& spec, const std::vector<cv::Mat>& views,
                                   const std::vector<std::string>& names, int min_views);

/// An AprilTag board: cols x rows tags of family `family` (black-square edge tag_m, centres
/// spacing_m apart), ids first_id + row * cols + col. Board frame: origin at the centre of
/// tag (col 0, row 0), x along a row (to the right on the printed page), y along a column
/// (up the page: row 0 is the bottom row), z out of the printed face (up when it lies face up
/// on the floor).
struct TagBoardSpec {
  std::string family = "tag36h11";
  int cols = 3;
  int rows = 2;
  double tag_m = 0.08;
  double spacing_m = 0.12;
  int first_id = 0;
};

/// Throws UsageError naming the option, the value and what is allowed (tags overlapping,
/// ids beyond the family).
void check_tag_board_spec(const TagBoardSpec& spec);

/// The corners of tag (col, row) in the board frame, in the detector's corner order.
std::vector<Vec3> tag_board_corners(const TagBoardSpec& spec, int col, int row);

/// The board's image at px_per_m, with the page's origin (top-left pixel centre) at board
/// coordinates `*origin_board_m` (x right, y up): white paper, the tags' bitmaps.
cv::Mat tag_board_image(const TagBoardSpec& spec, double px_per_m, Vec2* origin_board_m);

struct MountResult {
  Pose3 X_body_cam = Pose3::Identity();
  double rms_px = 0.0;  // RMS reprojection error of the board's corners
  int tags_used = 0;
};

/// The camera's mount from one grey view of the board lying at X_body_board: the detected
/// tags' corners against their board positions (cv::solvePnP with the camera's intrinsics
/// and distortion), X_body_cam = X_body_board inverse(X_cam_board). Throws UsageError naming
/// `image_name` when fewer than 2 of the board's tags are found.
MountResult solve_mount(const TagBoardSpec& spec, const Pose3& X_body_board,
                        const CameraConfig& camera, const cv::Mat& gray8,
                        const std::string& image_name);

}  // namespace canefollow
