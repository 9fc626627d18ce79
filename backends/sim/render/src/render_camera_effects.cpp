// What a real camera adds to the renderer's ideal image (CameraEffects): lens blur,
// vignetting, the exposure gain, sensor noise, quantisation and MJPEG compression.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "canefollow/sim/render.hpp"
#include "render_internal.hpp"

namespace canefollow::sim {

namespace {

// A normalised 1-D Gaussian kernel whose discrete variance is sigma_px^2: the sampled
// Gaussian's parameter is searched for, as below about 0.8 px a sampled Gaussian of sigma s
// has a variance well under s^2 (0.145 px^2 for s = 0.45).
cv::Mat psf_kernel(double sigma_px) {
  const int radius = static_cast<int>(std::ceil(3.0 * sigma_px)) + 1;
  const auto kernel = [radius](double s) {
    cv::Mat k(2 * radius + 1, 1, CV_64F);
    for (int i = -radius; i <= radius; ++i)
      k.at<double>(i + radius) = std::exp(-0.5 * i * i / (s * s));
    return cv::Mat(k / cv::sum(k)[0]);
  };
  const auto variance = [radius](const cv::Mat& k) {
    double v = 0.0;
    for (int i = -radius; i <= radius; ++i) v += k.at<double>(i + radius) * i * i;
    return v;
  };
  double lo = 0.05, hi = 2.0 * sigma_px + 0.1;
  for (int it = 0; it < 50; ++it) {
    const double mid = 0.5 * (lo + hi);
    (variance(kernel(mid)) < sigma_px * sigma_px ? lo : hi) = mid;
  }
  cv::Mat k;
  kernel(0.5 * (lo + hi)).convertTo(k, CV_32F);
  return k;
}

// Standard normal samples, drawn once per process from a fixed seed: a frame's noise is a
// contiguous run of them at an offset drawn from the frame's generator. Drawing 307,200
// normals per 640x480 frame took 0.8 ms, as long as the rest of the effects together; a run at
// another offset is other samples, independent pixel by pixel (two frames share a sample
// only where their offsets differ by less than the image's size, and then at other pixels).
constexpr std::size_t kNoiseTableSize = std::size_t{1} << 22;  // 4 Mi floats, 16 MB

const std::vector<float>& noise_table() {
  static const std::vector<float> table = [] {
    std::vector<float> t(kNoiseTableSize);
    cv::RNG rng(0x5eed0fa11u);
    cv::Mat view(1, static_cast<int>(t.size()), CV_32F, t.data());
    rng.fill(view, cv::RNG::NORMAL, 0.0, 1.0);
    return t;
  }();
  return table;
}

// The frame's standard normal noise, of `size`: a run of the table from an offset drawn from
// `seed`, or (an image larger than a quarter of the table) drawn afresh.
cv::Mat unit_noise(cv::Size size, uint64_t seed) {
  const auto n = static_cast<std::size_t>(size.area());
  if (n <= kNoiseTableSize / 4) {
    const std::vector<float>& table = noise_table();
    const std::size_t offset = static_cast<std::size_t>(seed % (kNoiseTableSize - n + 1));
    // (A read-only view: the caller only reads it.)
    return cv::Mat(size, CV_32F, const_cast<float*>(table.data() + offset));
  }
  cv::Mat noise(size, CV_32F);
  cv::RNG cv_rng(seed);
  cv_rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
  return noise;
}

}  // namespace

double CameraEffects::noise_sigma_grey(double signal_grey) const {
  const double k = grey_per_electron();
  return std::sqrt(k * read_noise_e * k * read_noise_e + k * std::max(0.0, signal_grey));
}

namespace render_detail {

cv::Mat apply_camera_effects(const cv::Mat& image, const RenderSettings& settings,
                             const cv::Mat& radius2, std::mt19937& rng, std::mt19937* effects_rng) {
  const CameraEffects& fx = settings.effects;
  const double gain = settings.lighting_gain;
  cv::Mat f;
  if (fx.lens_blur_sigma_px <= 0.0 && fx.vignetting_corner == 1.0) {
    image.convertTo(f, CV_32F, gain);
  } else {
    image.convertTo(f, CV_32F);
    if (fx.lens_blur_sigma_px > 0.0) {
      // The point spread function's sigma grows from the axis to the corner: the image
      // blurred at both, blended by the squared radius.
      cv::Mat centre;
      const cv::Mat k_centre = psf_kernel(fx.lens_blur_sigma_px);
      cv::sepFilter2D(f, centre, -1, k_centre, k_centre, cv::Point(-1, -1), 0.0,
                      cv::BORDER_REPLICATE);
      if (fx.lens_blur_corner_sigma_px > fx.lens_blur_sigma_px) {
        cv::Mat corner;
        const cv::Mat k_corner = psf_kernel(fx.lens_blur_corner_sigma_px);
        cv::sepFilter2D(f, corner, -1, k_corner, k_corner, cv::Point(-1, -1), 0.0,
                        cv::BORDER_REPLICATE);
        // (Plain loops: OpenCV's matrix expressions with mul() are ten times slower here.)
        for (int v = 0; v < f.rows; ++v) {
          const float* a = centre.ptr<float>(v);
          const float* b = corner.ptr<float>(v);
          const float* w = radius2.ptr<float>(v);
          float* out = centre.ptr<float>(v);
          for (int u = 0; u < f.cols; ++u) out[u] = a[u] + (b[u] - a[u]) * w[u];
        }
      }
      f = centre;
    }
    const auto falloff = static_cast<float>(1.0 - fx.vignetting_corner);
    const auto g = static_cast<float>(gain);
    for (int v = 0; v < f.rows; ++v) {
      float* p = f.ptr<float>(v);
      const float* w = radius2.ptr<float>(v);
      for (int u = 0; u < f.cols; ++u) p[u] *= g * (1.0f - falloff * w[u]);
    }
  }
  if (settings.noise_sigma > 0.0 || fx.full_well_e > 0.0) {
    // Drawn from `rng` either way, so its sequence does not depend on the effects.
    const uint64_t scene_seed = static_cast<uint64_t>(rng()) << 32 | rng();
    if (fx.full_well_e > 0.0) {
      // Photon transfer: variance (k read)^2 + k signal, k grey levels per electron; in
      // whole-image operations (vectorised).
      const uint64_t seed = static_cast<uint64_t>((*effects_rng)()) << 32 | (*effects_rng)();
      const cv::Mat noise = unit_noise(f.size(), seed);
      const double k = fx.grey_per_electron();
      const double read2 = k * fx.read_noise_e * k * fx.read_noise_e;
      cv::Mat sigma;
      cv::max(f, 0.0, sigma);
      sigma.convertTo(sigma, CV_32F, k, read2);
      cv::sqrt(sigma, sigma);
      cv::multiply(sigma, noise, sigma);
      f += sigma;
    } else {
      cv::scaleAdd(unit_noise(f.size(), scene_seed), settings.noise_sigma, f, f);
    }
  }
  cv::Mat out;
  f.convertTo(out, CV_8U);
  if (fx.jpeg_quality > 0) {
    // An MJPEG camera's frame: compressed in the camera, decoded on the host.
    std::vector<uchar> jpeg;
    cv::imencode(".jpg", out, jpeg,
                 {cv::IMWRITE_JPEG_QUALITY, std::clamp(fx.jpeg_quality, 1, 100)});
    out = cv::imdecode(jpeg, cv::IMREAD_GRAYSCALE);
  }
  return out;
}

}  // namespace render_detail

}  // namespace canefollow::sim
