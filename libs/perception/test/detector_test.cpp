// Tests of the AprilTag detector wrapper against the library's own test photographs
// (shared/testdata/apriltag-photos, expected detections produced by the AprilTag 3 library
// itself with tag36h11, decimate 1, refine_edges off) and of its input checks.
#include "canefollow/perception/detector.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <stdexcept>
#include <string>

#include "canefollow/config/config_yaml.hpp"
#include "canefollow/perception/pose.hpp"

namespace canefollow {
namespace {

const std::string kPhotoDir = CANEFOLLOW_SHARED_DIR "/testdata/apriltag-photos";

struct Expected {
  int id = -1;
  std::array<Vec2, 4> corners;
};

std::vector<Expected> read_expected(const std::string& path) {
  std::ifstream in(path);
  std::vector<Expected> out;
  const std::regex line_re(
      R"(^\s*(\d+)\s*,\s*\(([-\d.]+)\s+([-\d.]+)\)\s*,\s*\(([-\d.]+)\s+([-\d.]+)\)\s*,)"
      R"(\s*\(([-\d.]+)\s+([-\d.]+)\)\s*,\s*\(([-\d.]+)\s+([-\d.]+)\)\s*$)");
  std::string line;
  while (std::getline(in, line)) {
    std::smatch m;
    if (line.empty()) continue;
    if (!std::regex_match(line, m, line_re)) {
      ADD_FAILURE() << "unparsable line in " << path << ": " << line;
      continue;
    }
    Expected e;
    e.id = std::stoi(m[1]);
    for (size_t k = 0; k < 4; ++k) {
      // The files hold the library's own numbers; Detector reports OpenCV's pixel convention.
      e.corners[k] = Vec2(std::stod(m[2 + 2 * k]), std::stod(m[3 + 2 * k])) -
                     Vec2(kAprilTagPixelOffset, kAprilTagPixelOffset);
    }
    out.push_back(e);
  }
  return out;
}

std::vector<std::string> photo_stems() {
  std::vector<std::string> stems;
  for (const auto& entry : std::filesystem::directory_iterator(kPhotoDir)) {
    if (entry.path().extension() == ".jpg") stems.push_back(entry.path().stem().string());
  }
  std::sort(stems.begin(), stems.end());
  return stems;
}

double max_corner_distance(const std::array<Vec2, 4>& a, const std::array<Vec2, 4>& b) {
  double m = 0.0;
  for (size_t k = 0; k < 4; ++k) m = std::max(m, (a[k] - b[k]).norm());
  return m;
}

DetectorConfig photo_config() {
  DetectorConfig c;
  c.decimate = 1.0;
  c.refine_edges = false;
  c.min_decision_margin = 0.0;  // the library's test keeps every decoded tag
  c.max_hamming = 2;            // the library's default for tag36h11
  // The library's test's threshold (not the one derived from the default sensor noise).
  c.min_white_black_diff = kLibraryMinWhiteBlackDiff;
  return c;
}

// The photographs' tags with `config`: every expected tag found within 0.2 px, nothing else.
void expect_every_photo_tag(const DetectorConfig& config) {
  const auto stems = photo_stems();
  ASSERT_EQ(stems.size(), 3u) << "photos missing under " << kPhotoDir;
  Detector detector("tag36h11", config);
  int total = 0;
  double worst = 0.0;
  for (const std::string& stem : stems) {
    const cv::Mat gray = cv::imread(kPhotoDir + "/" + stem + ".jpg", cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(gray.empty()) << stem;
    const std::vector<Expected> expected = read_expected(kPhotoDir + "/" + stem + ".txt");
    const std::vector<TagDetection> found = detector.detect(gray, 3);
    EXPECT_EQ(found.size(), expected.size()) << stem;
    std::vector<bool> used(found.size(), false);
    for (const Expected& e : expected) {
      // Match by corners: the photos hold many tags with the same id.
      int best = -1;
      double best_d = 1e9;
      for (size_t j = 0; j < found.size(); ++j) {
        if (used[j] || found[j].tag_id != e.id) continue;
        const double d = max_corner_distance(found[j].corners_px, e.corners);
        if (d < best_d) {
          best_d = d;
          best = static_cast<int>(j);
        }
      }
      ASSERT_GE(best, 0) << stem << ": expected tag " << e.id << " at " << e.corners[0].transpose()
                         << " not found";
      used[static_cast<size_t>(best)] = true;
      EXPECT_LT(best_d, 0.2) << stem << ": tag at " << e.corners[0].transpose();
      EXPECT_EQ(found[static_cast<size_t>(best)].camera, 3);
      worst = std::max(worst, best_d);
      ++total;
    }
  }
  EXPECT_EQ(total, 12 + 25 + 10);  // README: 12, 25 and 10 tags
  ::testing::Test::RecordProperty("max_corner_error_px", std::to_string(worst));
  std::printf("photos at min_white_black_diff %d: %d tags matched, max corner error %.2e px\n",
              min_white_black_diff_for(config), total, worst);
}

TEST(DetectorPhotos, FindsEveryExpectedTagAndNothingElseWithin0p2Px) {
  expect_every_photo_tag(photo_config());
}

// The threshold derived from the robot's default sensor noise (2 grey levels: 14) and from
// noisier sensors (3 and 4 grey levels: 21 and 28) loses none of the 47 tags: their contrast
// in the photographs is far above it.
TEST(DetectorPhotos, NoiseDerivedThresholdsStillFindEveryExpectedTag) {
  for (const double sensor_noise_grey : {DetectorConfig{}.sensor_noise_grey, 3.0, 4.0}) {
    DetectorConfig c = photo_config();
    c.min_white_black_diff = 0;  // follow the noise
    c.sensor_noise_grey = sensor_noise_grey;
    SCOPED_TRACE("sensor_noise_grey " + std::to_string(sensor_noise_grey));
    expect_every_photo_tag(c);
  }
}

TEST(Detector, WhiteBlackThresholdFollowsTheSensorNoiseUnlessSet) {
  DetectorConfig c;
  EXPECT_EQ(c.sensor_noise_grey, 2.0);         // the simulator's image-mode noise
  EXPECT_EQ(min_white_black_diff_for(c), 14);  // round(7 x 2)
  // No noise, and 0.7 x 7 = 4.9, give the library's 5 (the floor).
  c.sensor_noise_grey = 0.0;
  EXPECT_EQ(min_white_black_diff_for(c), kLibraryMinWhiteBlackDiff);
  c.sensor_noise_grey = 0.7;
  EXPECT_EQ(min_white_black_diff_for(c), 5);
  c.sensor_noise_grey = 2.9;  // 20.3
  EXPECT_EQ(min_white_black_diff_for(c), 20);
  c.min_white_black_diff = 9;  // an explicit value wins over the noise
  EXPECT_EQ(min_white_black_diff_for(c), 9);
  // The table refuses what the library cannot take: beyond 30 grey levels of noise, a
  // threshold above 255, fewer than the 4 corner candidates a quad needs.
  for (const char* yaml : {"detector: {sensor_noise_grey: 31}",
                           "detector: {min_white_black_diff: 256}", "detector: {max_nmaxima: 3}"}) {
    EXPECT_THROW(config_from_yaml_string(yaml), ConfigError) << yaml;
  }
}

// libapriltag 3.3 blurs the image it segments in place (quad_sigma), and at decimate 1 that
// image is the caller's: without the Detector's copy, blur_sigma 0.8 changes 414,482 of the
// 425,867 pixels of this photograph (297,934 of 307,200 of a rendered frame), and a second
// call sees the twice-blurred frame (7 tags instead of 8). The frame must come back unchanged,
// and the copy must
// not change what is detected (a second call on the reused buffer, and a call on a clone, give
// the same detections). At decimate 1.5 the library blurs its decimated copy; checked too.
TEST(Detector, BlurNeverWritesTheCallersFrame) {
  const cv::Mat photo =
      cv::imread(kPhotoDir + "/34139872896_defdb2f8d9_c.jpg", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(photo.empty());
  for (const double decimate : {1.0, 1.5}) {
    SCOPED_TRACE("decimate " + std::to_string(decimate));
    DetectorConfig c = photo_config();
    c.decimate = decimate;
    c.blur_sigma = 0.8;
    Detector detector("tag36h11", c);
    cv::Mat frame = photo.clone();
    const std::vector<TagDetection> first = detector.detect(frame, 0);
    EXPECT_EQ(cv::countNonZero(frame != photo), 0) << "pixels of the caller's frame written";
    EXPECT_FALSE(first.empty());
    const std::vector<TagDetection> second = detector.detect(frame, 0);
    EXPECT_EQ(cv::countNonZero(frame != photo), 0);
    Detector fresh("tag36h11", c);
    const std::vector<TagDetection> on_clone = fresh.detect(photo.clone(), 0);
    ASSERT_EQ(second.size(), first.size());
    ASSERT_EQ(on_clone.size(), first.size());
    for (size_t i = 0; i < first.size(); ++i) {
      EXPECT_EQ(second[i].tag_id, first[i].tag_id);
      EXPECT_EQ(on_clone[i].tag_id, first[i].tag_id);
      EXPECT_EQ(max_corner_distance(second[i].corners_px, first[i].corners_px), 0.0);
      EXPECT_EQ(max_corner_distance(on_clone[i].corners_px, first[i].corners_px), 0.0);
    }
  }
}

TEST(DetectorPhotos, CornerOrderGivesPosesThatFaceTheCamera) {
  // With the library's corner order and tag_object_corners, every real detection must solve
  // to a tag in front of the camera seen from its printed side: t_z > 0 and the tag's z axis
  // (into the tag) pointing away from the camera, (R e_z) . t > 0. A reversed (mirrored)
  // order would put the tag's back towards the camera. Intrinsics are a plausible guess for
  // the 799x533 photos; the test does not depend on them being exact.
  CameraConfig cam;
  cam.width = 799;
  cam.height = 533;
  cam.fx = cam.fy = 700.0;
  cam.cx = 399.0;
  cam.cy = 266.0;
  Detector detector("tag36h11", photo_config());
  int checked = 0;
  for (const std::string& stem : photo_stems()) {
    const cv::Mat gray = cv::imread(kPhotoDir + "/" + stem + ".jpg", cv::IMREAD_GRAYSCALE);
    for (const TagDetection& d : detector.detect(gray, 0)) {
      const TagPose pose = solve_tag_pose(d, cam, 0.1);
      ASSERT_GE(pose.n_solutions, 1);
      const Pose3& X = pose.solutions[0].X_cam_tag;
      EXPECT_GT(X.translation().z(), 0.0) << stem;
      EXPECT_GT(X.linear().col(2).dot(X.translation()), 0.0) << stem;
      // The library's centre lies inside the quad, at the projection of the tag origin.
      const auto c = project_to_pixels({X.translation()}, cam);
      EXPECT_LT((c[0] - d.center_px).norm(), 1.5) << stem;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 47);
}

TEST(Detector, UnknownFamilyNamesItAndTheAllowedOnes) {
  try {
    Detector d("tag99h1");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("tag99h1"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("tag36h11"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("tagStandard41h12"));
  }
}

TEST(Detector, ShipsTheDebianFamilies) {
  for (const char* name : {"tag36h11", "tag25h9", "tag16h5", "tagStandard41h12", "tagCircle21h7"}) {
    EXPECT_NO_THROW(check_tag_family(name)) << name;
  }
  EXPECT_EQ(tag_family_size("tag36h11"), 587);  // the tag36h11 family has 587 codes
  EXPECT_EQ(tag_family_size("tag16h5"), 30);
}

TEST(Detector, RejectsEmptyAndNonGrayImages) {
  Detector d;
  EXPECT_THROW(d.detect(cv::Mat(), 0), std::invalid_argument);
  EXPECT_THROW(d.detect(cv::Mat(10, 10, CV_8UC3, cv::Scalar::all(0)), 0), std::invalid_argument);
  EXPECT_THROW(d.detect(cv::Mat(10, 10, CV_16UC1, cv::Scalar::all(0)), 0), std::invalid_argument);
  EXPECT_TRUE(d.detect(cv::Mat(48, 64, CV_8UC1, cv::Scalar::all(128)), 0).empty());
}

// libapriltag 3.3 read out of bounds (segfault, exit 139 of `canefollow detect`) on an image 2
// rows high or less after its decimation: 100x2 px, 5x5 at decimate 1.5 (5 / 3 * 2 = 2 rows),
// 16x16 at decimate 8 (1 + 15 / 8 = 2 rows). Without the size check this test crashes.
TEST(Detector, ImageTooSmallForTheDecimationHasNoDetections) {
  struct Case {
    int width, height;
    double decimate;
  };
  for (const Case& c : {Case{100, 2, 1.0}, Case{5, 5, 1.5}, Case{16, 16, 8.0}, Case{2, 100, 1.5},
                        Case{1, 1, 1.0}, Case{7, 640, 1.0}}) {
    SCOPED_TRACE(std::to_string(c.width) + "x" + std::to_string(c.height) + " at " +
                 std::to_string(c.decimate));
    DetectorConfig config;
    config.decimate = c.decimate;
    Detector d("tag36h11", config);
    EXPECT_FALSE(detector_accepts_size(c.width, c.height, c.decimate));
    cv::Mat noise(c.height, c.width, CV_8UC1);
    cv::randu(noise, 0, 256);
    EXPECT_TRUE(d.detect(noise, 0).empty());
  }
  // The smallest accepted sizes (8 px each way after decimation) run the library.
  for (const Case& c : {Case{8, 8, 1.0}, Case{12, 12, 1.5}, Case{57, 57, 8.0}}) {
    EXPECT_TRUE(detector_accepts_size(c.width, c.height, c.decimate));
    EXPECT_FALSE(detector_accepts_size(c.width - 1, c.height, c.decimate));
    EXPECT_FALSE(detector_accepts_size(c.width, c.height - 1, c.decimate));
    DetectorConfig config;
    config.decimate = c.decimate;
    Detector d("tag36h11", config);
    cv::Mat noise(c.height, c.width, CV_8UC1);
    cv::randu(noise, 0, 256);
    EXPECT_NO_THROW(d.detect(noise, 0));
  }
}

// The parameter table owns the detector's ranges: a configuration outside them is refused by
// validate() naming the key, the value and the range (the Detector itself only asserts them).
TEST(Detector, TheTableRefusesOutOfRangeDetectorKeysNamingThem) {
  struct Bad {
    const char* key;
    void (*set)(Config&);
    const char* value;
  };
  const Bad bad[] = {
      {"detector.decimate", [](Config& c) { c.detector.decimate = 0.5; }, "0.5"},
      {"detector.max_hamming", [](Config& c) { c.detector.max_hamming = 3; }, "3"},
      {"detector.threads", [](Config& c) { c.detector.threads = 0; }, "0"},
  };
  for (const Bad& b : bad) {
    Config c = default_config();
    b.set(c);
    try {
      static_cast<void>(validate(c));
      ADD_FAILURE() << b.key << ": no error";
    } catch (const ConfigError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr(b.key));
      EXPECT_THAT(e.what(), ::testing::HasSubstr(b.value));
    }
  }
}

// The parameter table's range of every numeric detector.* key is one the Detector accepts
// (its debug assertions): a file the validator passes never trips the detector.
// Each key at both ends, the others at their defaults, runs on a photo.
TEST(Detector, AcceptsEveryDetectorKeyAtBothEndsOfTheTablesRange) {
  const cv::Mat photo =
      cv::imread(kPhotoDir + "/34139872896_defdb2f8d9_c.jpg", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(photo.empty());
  int checked = 0;
  for (const NumericKeyLimits& k : numeric_key_limits(default_config())) {
    if (k.key.rfind("detector.", 0) != 0) continue;
    for (const double v : {k.min, k.max}) {
      Config c = default_config();
      k.set(c, v);
      SCOPED_TRACE(k.key + " = " + std::to_string(v));
      // The Detector's debug assertions hold at the table's bounds (a debug build checks).
      EXPECT_NO_THROW(Detector("tag36h11", c.detector).detect(photo, 0));
      ++checked;
    }
  }
  // The 15 numeric detector keys (with full_search_hz, window_px, workers).
  EXPECT_EQ(checked, 2 * 15);
  // Every quad-threshold key at its upper bound at once still runs.
  DetectorConfig c;
  c.min_white_black_diff = 255;
  c.min_cluster_pixels = 10000;
  c.max_nmaxima = 100;
  c.critical_angle_deg = 80.0;
  c.max_line_fit_mse = 1000.0;
  c.deglitch = true;
  Detector d("tag36h11", c);
  EXPECT_NO_THROW(d.detect(photo, 0));
}

TEST(TagBitmap, Tag36h11HasWhiteBorderBlackRingAndData) {
  const TagBitmap b = tag_bitmap("tag36h11", 0);
  ASSERT_EQ(b.total_width, 10);
  ASSERT_EQ(b.width_at_border, 8);
  ASSERT_EQ(b.cells.rows, 10);
  ASSERT_EQ(b.cells.cols, 10);
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(b.cells.at<uint8_t>(0, i), 255);  // outer white border
    EXPECT_EQ(b.cells.at<uint8_t>(i, 9), 255);
    if (i >= 1 && i <= 8) {
      EXPECT_EQ(b.cells.at<uint8_t>(1, i), 0);  // black ring
      EXPECT_EQ(b.cells.at<uint8_t>(i, 8), 0);
    }
  }
  EXPECT_THROW(tag_bitmap("tag36h11", 587), std::invalid_argument);
}

TEST(Detector, FindsAnUpscaledBitmapWithCornersInLibraryOrder) {
  // Tag 5 drawn axis-aligned, 20 px per cell, on grey: the black square covers cells 1..8,
  // i.e. pixels 60..219 of the 280 px canvas (the tag image at offset 40), whose outer edges
  // are at 59.5 and 219.5 with pixel centres at integers (OpenCV's convention). Corner 0 is
  // bottom-left as printed: the largest y and smallest x. The library alone would say 60/220.
  const TagBitmap b = tag_bitmap("tag36h11", 5);
  cv::Mat big;
  cv::resize(b.cells, big, cv::Size(200, 200), 0, 0, cv::INTER_NEAREST);
  cv::Mat canvas(280, 280, CV_8UC1, cv::Scalar::all(128));
  big.copyTo(canvas(cv::Rect(40, 40, 200, 200)));
  Detector d;
  const auto found = d.detect(canvas, 1);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].tag_id, 5);
  EXPECT_EQ(found[0].hamming, 0);
  EXPECT_GT(found[0].decision_margin, 50.0);
  const std::array<Vec2, 4> want{Vec2(59.5, 219.5), Vec2(219.5, 219.5), Vec2(219.5, 59.5),
                                 Vec2(59.5, 59.5)};
  EXPECT_LT(max_corner_distance(found[0].corners_px, want), 0.3);
  EXPECT_NEAR(found[0].center_px.x(), 139.5, 0.3);
  EXPECT_NEAR(found[0].center_px.y(), 139.5, 0.3);
}

}  // namespace
}  // namespace canefollow
