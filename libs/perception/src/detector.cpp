// AprilTag 3 detector wrapper (spec/system.md section 3, item 1).
#include "canefollow/perception/detector.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "canefollow/geometry/expects.hpp"

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>
}

namespace canefollow {
namespace {

struct FamilyEntry {
  const char* name;
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};

const std::vector<FamilyEntry>& family_table() {
  static const std::vector<FamilyEntry> table{
      {"tag36h11", tag36h11_create, tag36h11_destroy},
      {"tag36h10", tag36h10_create, tag36h10_destroy},
      {"tag25h9", tag25h9_create, tag25h9_destroy},
      {"tag16h5", tag16h5_create, tag16h5_destroy},
      {"tagCircle21h7", tagCircle21h7_create, tagCircle21h7_destroy},
      {"tagCircle49h12", tagCircle49h12_create, tagCircle49h12_destroy},
      {"tagCustom48h12", tagCustom48h12_create, tagCustom48h12_destroy},
      {"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
      {"tagStandard52h13", tagStandard52h13_create, tagStandard52h13_destroy},
  };
  return table;
}

const FamilyEntry& find_family(const std::string& family) {
  for (const FamilyEntry& e : family_table()) {
    if (family == e.name) return e;
  }
  throw std::invalid_argument(fmt::format("tag family '{}' is not known; allowed: {}", family,
                                          fmt::join(available_tag_families(), ", ")));
}

struct FamilyDeleter {
  void (*destroy)(apriltag_family_t*) = nullptr;
  void operator()(apriltag_family_t* f) const {
    if (f != nullptr && destroy != nullptr) destroy(f);
  }
};
using FamilyPtr = std::unique_ptr<apriltag_family_t, FamilyDeleter>;

FamilyPtr make_family(const std::string& family) {
  const FamilyEntry& e = find_family(family);
  return FamilyPtr(e.create(), FamilyDeleter{e.destroy});
}

struct DetectorDeleter {
  void operator()(apriltag_detector_t* d) const { apriltag_detector_destroy(d); }
};

struct DetectionsDeleter {
  void operator()(zarray_t* z) const { apriltag_detections_destroy(z); }
};

// The library's largest correctable hamming distance (apriltag.h: "the detector cannot
// detect tags with a hamming distance greater than 2").
[[maybe_unused]] constexpr int kMaxHamming = 2;

}  // namespace

const std::vector<std::string>& available_tag_families() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const FamilyEntry& e : family_table()) v.emplace_back(e.name);
    return v;
  }();
  return names;
}

void check_tag_family(const std::string& family) {
  static_cast<void>(find_family(family));
}

namespace {

// What the parameter table (libs/config) guarantees of a configuration's detector.* keys:
// checked in debug builds only (geometry/expects.hpp).
void expects_valid(const DetectorConfig& c) {
  CF_EXPECTS(c.decimate >= 1.0 && c.decimate <= 8.0, "detector.decimate in [1, 8]");
  CF_EXPECTS(c.blur_sigma >= 0.0 && c.blur_sigma <= 10.0, "detector.blur_sigma in [0, 10]");
  CF_EXPECTS(c.threads >= 1 && c.threads <= 64, "detector.threads in 1..64");
  CF_EXPECTS(c.sharpening >= 0.0 && c.sharpening <= 10.0, "detector.sharpening in [0, 10]");
  CF_EXPECTS(c.max_hamming >= 0 && c.max_hamming <= kMaxHamming,
             "detector.max_hamming in 0..kMaxHamming");
  CF_EXPECTS(c.min_decision_margin >= 0.0 && c.min_decision_margin <= 255.0,
             "detector.min_decision_margin in [0, 255]");
  CF_EXPECTS(c.sensor_noise_grey >= 0.0 && c.sensor_noise_grey <= 30.0,
             "detector.sensor_noise_grey in [0, 30]");
  CF_EXPECTS(c.min_white_black_diff >= 0 && c.min_white_black_diff <= 255,
             "detector.min_white_black_diff in 0..255");
  CF_EXPECTS(c.min_cluster_pixels >= 0 && c.min_cluster_pixels <= 10000,
             "detector.min_cluster_pixels in 0..10000");
  CF_EXPECTS(c.max_nmaxima >= 4 && c.max_nmaxima <= 100, "detector.max_nmaxima in 4..100");
  CF_EXPECTS(c.critical_angle_deg >= 0.0 && c.critical_angle_deg <= 80.0,
             "detector.critical_angle_deg in [0, 80]");
  CF_EXPECTS(c.max_line_fit_mse >= 0.0 && c.max_line_fit_mse <= 1000.0,
             "detector.max_line_fit_mse in [0, 1000]");
  static_cast<void>(c);  // unused when NDEBUG
}

}  // namespace

int min_white_black_diff_for(const DetectorConfig& c) {
  if (c.min_white_black_diff > 0) return c.min_white_black_diff;
  const double from_noise = std::round(kWhiteBlackDiffPerNoiseGrey * c.sensor_noise_grey);
  // sensor_noise_grey is checked to [0, 30], so the product fits an int; NaN gives the floor.
  if (!(from_noise > kLibraryMinWhiteBlackDiff)) return kLibraryMinWhiteBlackDiff;
  return static_cast<int>(std::min(from_noise, 255.0));
}

bool detector_accepts_size(int width_px, int height_px, double decimate) {
  return decimated_px(width_px, decimate) >= kMinDecimatedImagePx &&
         decimated_px(height_px, decimate) >= kMinDecimatedImagePx;
}

int tag_family_size(const std::string& family) {
  const FamilyPtr f = make_family(family);
  return static_cast<int>(f->ncodes);
}

TagBitmap tag_bitmap(const std::string& family, int id) {
  const FamilyPtr f = make_family(family);
  if (id < 0 || id >= static_cast<int>(f->ncodes)) {
    throw std::invalid_argument(fmt::format(
        "tag id {} is out of range for family '{}'; allowed: 0..{}", id, family, f->ncodes - 1));
  }
  image_u8_t* im = apriltag_to_image(f.get(), static_cast<uint32_t>(id));
  TagBitmap out;
  out.width_at_border = f->width_at_border;
  out.total_width = f->total_width;
  // Copy out, then free as image_u8_destroy does (it is not exported by Debian's library).
  out.cells =
      cv::Mat(im->height, im->width, CV_8UC1, im->buf, static_cast<size_t>(im->stride)).clone();
  std::free(im->buf);
  std::free(im);
  return out;
}

struct Detector::Impl {
  std::string family_name;
  DetectorConfig config;
  FamilyPtr family;
  std::unique_ptr<apriltag_detector_t, DetectorDeleter> detector;
  // libapriltag 3.3 blurs the image it segments in place, and at decimate 1 (no decimated
  // copy) that image is the caller's: the library then gets this copy instead.
  bool library_writes_input = false;
  cv::Mat input_copy;
};

Detector::Detector(const std::string& family, const DetectorConfig& config)
    : impl_(std::make_unique<Impl>()) {
  expects_valid(config);
  impl_->family_name = family;
  impl_->config = config;
  impl_->family = make_family(family);
  impl_->detector.reset(apriltag_detector_create());
  if (!impl_->detector) throw std::runtime_error("apriltag_detector_create failed");
  apriltag_detector_t* td = impl_->detector.get();
  apriltag_detector_add_family_bits(td, impl_->family.get(), config.max_hamming);
  td->quad_decimate = static_cast<float>(config.decimate);
  td->quad_sigma = static_cast<float>(config.blur_sigma);
  td->nthreads = config.threads;
  td->refine_edges = config.refine_edges;
  td->decode_sharpening = config.sharpening;
  td->qtp.min_white_black_diff = min_white_black_diff_for(config);
  td->qtp.min_cluster_pixels = config.min_cluster_pixels;
  td->qtp.max_nmaxima = config.max_nmaxima;
  // The quad fit tests cos_critical_rad (apriltag_quad_thresh.c fit_quad); both are set.
  const double critical_rad = deg_to_rad(config.critical_angle_deg);
  td->qtp.critical_rad = static_cast<float>(critical_rad);
  td->qtp.cos_critical_rad = static_cast<float>(std::cos(critical_rad));
  td->qtp.max_line_fit_mse = static_cast<float>(config.max_line_fit_mse);
  td->qtp.deglitch = config.deglitch ? 1 : 0;
  // apriltag_detector_detect: the quad image is the input itself unless quad_decimate > 1,
  // and a non-zero quad_sigma filters the quad image in place.
  impl_->library_writes_input = !(td->quad_decimate > 1.0f) && td->quad_sigma != 0.0f;
}

Detector::~Detector() = default;
Detector::Detector(Detector&&) noexcept = default;
Detector& Detector::operator=(Detector&&) noexcept = default;

const std::string& Detector::family() const {
  return impl_->family_name;
}
const DetectorConfig& Detector::config() const {
  return impl_->config;
}

std::vector<TagDetection> Detector::detect(const cv::Mat& gray8, int camera_index) {
  if (gray8.empty()) throw std::invalid_argument("detector input image is empty");
  if (gray8.type() != CV_8UC1) {
    throw std::invalid_argument(fmt::format(
        "detector input image has OpenCV type {} with {} channel(s); allowed: CV_8UC1 (8-bit gray)",
        gray8.type(), gray8.channels()));
  }
  // The library reads out of bounds on an image too small after its decimation.
  if (!detector_accepts_size(gray8.cols, gray8.rows, impl_->config.decimate)) return {};
  // The library reads the pixels in place (stride = row step). It writes them only when it
  // would blur them: then it gets a copy (copyTo allocates it again only when the frame's size
  // changes).
  const cv::Mat* input = &gray8;
  if (impl_->library_writes_input) {
    gray8.copyTo(impl_->input_copy);
    input = &impl_->input_copy;
  }
  image_u8_t im{input->cols, input->rows, static_cast<int32_t>(input->step[0]),
                const_cast<uint8_t*>(input->ptr<uint8_t>(0))};
  std::unique_ptr<zarray_t, DetectionsDeleter> found(
      apriltag_detector_detect(impl_->detector.get(), &im));
  std::vector<TagDetection> out;
  if (!found) return out;
  const int n = zarray_size(found.get());
  out.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    apriltag_detection_t* det = nullptr;
    zarray_get(found.get(), i, &det);
    if (det->hamming > impl_->config.max_hamming) continue;
    if (det->decision_margin < impl_->config.min_decision_margin) continue;
    TagDetection d;
    d.camera = camera_index;
    d.tag_id = det->id;
    const Vec2 shift(kAprilTagPixelOffset, kAprilTagPixelOffset);
    for (size_t k = 0; k < 4; ++k) d.corners_px[k] = Vec2(det->p[k][0], det->p[k][1]) - shift;
    d.center_px = Vec2(det->c[0], det->c[1]) - shift;
    d.hamming = det->hamming;
    d.decision_margin = static_cast<double>(det->decision_margin);
    out.push_back(d);
  }
  return out;
}

}  // namespace canefollow
