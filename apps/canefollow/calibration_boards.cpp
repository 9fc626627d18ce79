// The solves of `canefollow calibrate` (calibration_boards.hpp, docs/calibration.md).
#include "calibration_boards.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <utility>

#include "canefollow/perception/detector.hpp"
#include "canefollow/perception/opencv_camera.hpp"
#include "commands.hpp"

namespace canefollow {

namespace {

const std::vector<std::pair<std::string, cv::aruco::PREDEFINED_DICTIONARY_NAME>>& dictionaries() {
  using namespace cv::aruco;
  static const std::vector<std::pair<std::string, PREDEFINED_DICTIONARY_NAME>> d{
      {"4X4_50", DICT_4X4_50},     {"4X4_100", DICT_4X4_100},   {"4X4_250", DICT_4X4_250},
      {"4X4_1000", DICT_4X4_1000}, {"5X5_50", DICT_5X5_50},     {"5X5_100", DICT_5X5_100},
      {"5X5_250", DICT_5X5_250},   {"5X5_1000", DICT_5X5_1000}, {"6X6_50", DICT_6X6_50},
      {"6X6_100", DICT_6X6_100},   {"6X6_250", DICT_6X6_250},   {"6X6_1000", DICT_6X6_1000},
      {"7X7_50", DICT_7X7_50},     {"7X7_100", DICT_7X7_100},   {"7X7_250", DICT_7X7_250},
      {"7X7_1000", DICT_7X7_1000}};
  return d;
}

/// The dictionary's size: the number after the underscore.
int dictionary_size(const std::string& name) {
  return std::stoi(name.substr(name.find('_') + 1));
}

cv::Ptr<cv::aruco::CharucoBoard> make_board(const CharucoSpec& spec) {
  check_charuco_spec(spec);
  cv::aruco::PREDEFINED_DICTIONARY_NAME id = cv::aruco::DICT_5X5_100;
  for (const auto& [name, value] : dictionaries()) {
    if (name == spec.dictionary) id = value;
  }
  return cv::aruco::CharucoBoard::create(
      spec.squares_x, spec.squares_y, static_cast<float>(spec.square_m),
      static_cast<float>(spec.marker_m), cv::aruco::getPredefinedDictionary(id));
}

}  // namespace

const std::vector<std::string>& charuco_dictionaries() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& d : dictionaries()) n.push_back(d.first);
    return n;
  }();
  return names;
}

void check_charuco_spec(const CharucoSpec& spec) {
  if (spec.squares_x < 3 || spec.squares_y < 3 || spec.squares_x > 50 || spec.squares_y > 50) {
    throw UsageError(fmt::format("--squares {}x{}: allowed: 3 to 50 squares each way",
                                 spec.squares_x, spec.squares_y));
  }
  if (!(spec.square_m > 0.0 && spec.square_m <= 1.0)) {
    throw UsageError(fmt::format("--square-m {}: allowed: (0, 1] m", spec.square_m));
  }
  if (!(spec.marker_m > 0.0 && spec.marker_m < spec.square_m)) {
    throw UsageError(fmt::format("--marker-m {}: allowed: (0, --square-m = {}) m", spec.marker_m,
                                 spec.square_m));
  }
  const auto& names = charuco_dictionaries();
  if (std::find(names.begin(), names.end(), spec.dictionary) == names.end()) {
    throw UsageError(
        fmt::format("--dictionary {}: allowed: {}", spec.dictionary, fmt::join(names, ", ")));
  }
  const int markers = spec.squares_x * spec.squares_y / 2;
  if (markers > dictionary_size(spec.dictionary)) {
    throw UsageError(fmt::format(
        "--squares {}x{} needs {} markers, more than --dictionary {} has; allowed: a larger "
        "dictionary or fewer squares",
        spec.squares_x, spec.squares_y, markers, spec.dictionary));
  }
}

cv::Mat charuco_board_image(const CharucoSpec& spec, int px_per_square) {
  cv::Mat img;
  make_board(spec)->draw(cv::Size(spec.squares_x * px_per_square, spec.squares_y * px_per_square),
                         img, 0, 1);
  return img;
}

IntrinsicsResult calibrate_charuco(const CharucoSpec& spec, const std::vector<cv::Mat>& views,
                                   const std::vector<std::string>& names, int min_views) {
  const auto board = make_board(spec);
  IntrinsicsResult result;
  std::vector<cv::Mat> all_corners;
  std::vector<cv::Mat> all_ids;
  cv::Size size;
  const auto params = cv::aruco::DetectorParameters::create();
  for (std::size_t i = 0; i < views.size(); ++i) {
    const cv::Mat& view = views[i];
    if (size.empty()) size = view.size();
    if (view.size() != size) {
      throw UsageError(fmt::format("{}: the image is {}x{}, the first {}x{}; allowed: one size",
                                   names[i], view.cols, view.rows, size.width, size.height));
    }
    std::vector<std::vector<cv::Point2f>> marker_corners;
    std::vector<int> marker_ids;
    cv::aruco::detectMarkers(view, board->dictionary, marker_corners, marker_ids, params);
    cv::Mat corners;
    cv::Mat ids;
    if (marker_ids.size() >= 2) {
      cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, view, board, corners, ids);
    }
    if (ids.total() < static_cast<std::size_t>(kMinCharucoCorners)) {
      result.skipped.push_back(fmt::format("{}: {} markers, {} ChArUco corners (at least {})",
                                           names[i], marker_ids.size(), ids.total(),
                                           kMinCharucoCorners));
      continue;
    }
    if (cv::aruco::testCharucoCornersCollinear(board, ids)) {
      result.skipped.push_back(fmt::format("{}: the corners found lie on one line", names[i]));
      continue;
    }
    all_corners.push_back(corners);
    all_ids.push_back(ids);
  }
  result.views_used = static_cast<int>(all_corners.size());
  if (result.views_used < min_views) {
    std::string why;
    for (const auto& s : result.skipped) why += "; " + s;
    throw UsageError(
        fmt::format("calibrate intrinsics: the board is in {} of {} images; "
                    "allowed: at least {}{}",
                    result.views_used, views.size(), min_views, why));
  }
  cv::Mat K = cv::Mat::eye(3, 3, CV_64F);
  cv::Mat D = cv::Mat::zeros(1, 5, CV_64F);
  result.rms_px = cv::aruco::calibrateCameraCharuco(all_corners, all_ids, board, size, K, D,
                                                    cv::noArray(), cv::noArray(), cv::CALIB_FIX_K3);
  CameraConfig& c = result.camera;
  c.width = size.width;
  c.height = size.height;
  c.fx = K.at<double>(0, 0);
  c.fy = K.at<double>(1, 1);
  c.cx = K.at<double>(0, 2);
  c.cy = K.at<double>(1, 2);
  for (int k = 0; k < 5; ++k) c.distortion[static_cast<std::size_t>(k)] = D.at<double>(0, k);
  return result;
}

void check_tag_board_spec(const TagBoardSpec& spec) {
  try {
    check_tag_family(spec.family);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--family: ") + e.what());
  }
  if (spec.cols < 1 || spec.rows < 1 || spec.cols * spec.rows < 2 || spec.cols > 20 ||
      spec.rows > 20) {
    throw UsageError(fmt::format("--tags {}x{}: allowed: 1 to 20 each way, at least 2 tags",
                                 spec.cols, spec.rows));
  }
  if (!(spec.tag_m > 0.0 && spec.tag_m <= 1.0)) {
    throw UsageError(fmt::format("--tag-m {}: allowed: (0, 1] m", spec.tag_m));
  }
  const TagBitmap bitmap = tag_bitmap(spec.family, 0);
  const double total_m = spec.tag_m * bitmap.total_width / bitmap.width_at_border;
  if (!(spec.spacing_m >= total_m && spec.spacing_m <= 2.0)) {
    throw UsageError(fmt::format(
        "--spacing-m {}: the tags (with their white border {:.4g} m wide) overlap; allowed: "
        "[{:.4g}, 2] m",
        spec.spacing_m, total_m, total_m));
  }
  const int last = spec.first_id + spec.cols * spec.rows - 1;
  if (spec.first_id < 0 || last >= tag_family_size(spec.family)) {
    throw UsageError(
        fmt::format("--first-id {}: ids {} to {} do not all exist in {}; allowed: "
                    "0 to {}",
                    spec.first_id, spec.first_id, last, spec.family,
                    tag_family_size(spec.family) - spec.cols * spec.rows));
  }
}

std::vector<Vec3> tag_board_corners(const TagBoardSpec& spec, int col, int row) {
  const double x = col * spec.spacing_m;
  const double y = row * spec.spacing_m;
  const double h = spec.tag_m / 2.0;
  // The detector's order (types.hpp): (-1, 1), (1, 1), (1, -1), (-1, -1) in the tag's x-right,
  // y-down coordinates; the board's y is up the page.
  return {Vec3(x - h, y - h, 0), Vec3(x + h, y - h, 0), Vec3(x + h, y + h, 0),
          Vec3(x - h, y + h, 0)};
}

cv::Mat tag_board_image(const TagBoardSpec& spec, double px_per_m, Vec2* origin_board_m) {
  check_tag_board_spec(spec);
  std::vector<TagBitmap> bitmaps;
  for (int i = 0; i < spec.cols * spec.rows; ++i) {
    bitmaps.push_back(tag_bitmap(spec.family, spec.first_id + i));
  }
  const TagBitmap first = tag_bitmap(spec.family, spec.first_id);
  const double cell_m = spec.tag_m / first.width_at_border;
  const double half_total_m = 0.5 * cell_m * first.total_width;
  const double x0 = -half_total_m - cell_m;  // one more white cell of margin
  const double y1 = (spec.rows - 1) * spec.spacing_m + half_total_m + cell_m;
  const int w = static_cast<int>(std::ceil(((spec.cols - 1) * spec.spacing_m - 2 * x0) * px_per_m));
  const int h = static_cast<int>(std::ceil((y1 + half_total_m + cell_m) * px_per_m));
  const Vec2 origin(x0 + 0.5 / px_per_m, y1 - 0.5 / px_per_m);
  if (origin_board_m != nullptr) *origin_board_m = origin;
  cv::Mat img(h, w, CV_8UC1, cv::Scalar(255));
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const double x = origin.x() + u / px_per_m;
      const double y = origin.y() - v / px_per_m;
      const int col = static_cast<int>(std::lround(x / spec.spacing_m));
      const int row = static_cast<int>(std::lround(y / spec.spacing_m));
      if (col < 0 || col >= spec.cols || row < 0 || row >= spec.rows) continue;
      // Bitmap cell (c, r), r counted down from the tag's top edge.
      const double c = (x - col * spec.spacing_m + half_total_m) / cell_m;
      const double r = (row * spec.spacing_m + half_total_m - y) / cell_m;
      const TagBitmap& b = bitmaps[static_cast<std::size_t>(row * spec.cols + col)];
      if (c < 0 || r < 0 || c >= b.total_width || r >= b.total_width) continue;
      img.at<unsigned char>(v, u) =
          b.cells.at<unsigned char>(static_cast<int>(r), static_cast<int>(c));
    }
  }
  return img;
}

MountResult solve_mount(const TagBoardSpec& spec, const Pose3& X_body_board,
                        const CameraConfig& camera, const cv::Mat& gray8,
                        const std::string& image_name) {
  check_tag_board_spec(spec);
  if (gray8.cols != camera.width || gray8.rows != camera.height) {
    throw UsageError(
        fmt::format("{}: the image is {}x{}, the camera's calibration {}x{}; "
                    "allowed: the calibrated size",
                    image_name, gray8.cols, gray8.rows, camera.width, camera.height));
  }
  DetectorConfig config;
  config.decimate = 1.0;  // full resolution: the corners as sharp as the detector gives them
  Detector detector(spec.family, config);
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  MountResult result;
  for (const TagDetection& d : detector.detect(gray8, 0)) {
    const int k = d.tag_id - spec.first_id;
    if (k < 0 || k >= spec.cols * spec.rows) continue;
    const auto corners = tag_board_corners(spec, k % spec.cols, k / spec.cols);
    for (std::size_t i = 0; i < 4; ++i) {
      object.emplace_back(corners[i].x(), corners[i].y(), corners[i].z());
      image.emplace_back(d.corners_px[i].x(), d.corners_px[i].y());
    }
    ++result.tags_used;
  }
  if (result.tags_used < 2) {
    throw UsageError(
        fmt::format("{}: {} of the board's tags ({} {} to {}) found; allowed: at "
                    "least 2",
                    image_name, result.tags_used, spec.family, spec.first_id,
                    spec.first_id + spec.cols * spec.rows - 1));
  }
  const cv::Mat K = camera_matrix(camera);
  const cv::Mat D = distortion_coeffs(camera);
  cv::Mat rvec;
  cv::Mat tvec;
  cv::solvePnP(object, image, K, D, rvec, tvec, false, cv::SOLVEPNP_IPPE);
  cv::solvePnPRefineLM(object, image, K, D, rvec, tvec);
  std::vector<cv::Point2d> reprojected;
  cv::projectPoints(object, rvec, tvec, K, D, reprojected);
  double sum2 = 0.0;
  for (std::size_t i = 0; i < image.size(); ++i) {
    const cv::Point2d e = reprojected[i] - image[i];
    sum2 += e.dot(e);
  }
  result.rms_px = std::sqrt(sum2 / static_cast<double>(image.size()));
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Pose3 X_cam_board = Pose3::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) X_cam_board.linear()(r, c) = R.at<double>(r, c);
    X_cam_board.translation()(r) = tvec.at<double>(r);
  }
  result.X_body_cam = X_body_board * X_cam_board.inverse();
  return result;
}

}  // namespace canefollow
