// What a real camera adds to the renderer's ideal image (CameraEffects): lens blur,
// vignetting, the exposure gain, sensor noise, quantisation and MJPEG compression.
#include <algorithm>
#include <cmath>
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
    cv::Mat noise(f.size(), CV_32F);
    // Drawn from `rng` either way, so its sequence does not depend on the effects.
    const uint64_t scene_seed = static_cast<uint64_t>(rng()) << 32 | rng();
    if (fx.full_well_e > 0.0) {
      // Photon transfer: variance (k read)^2 + k signal, k grey levels per electron.
      const uint64_t seed = static_cast<uint64_t>((*effects_rng)()) << 32 | (*effects_rng)();
      cv::RNG cv_rng(seed);
      cv_rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
      const auto k = static_cast<float>(fx.grey_per_electron());
      const auto read2 = static_cast<float>(fx.grey_per_electron() * fx.read_noise_e *
                                            fx.grey_per_electron() * fx.read_noise_e);
      for (int v = 0; v < f.rows; ++v) {
        float* p = f.ptr<float>(v);
        const float* n = noise.ptr<float>(v);
        for (int u = 0; u < f.cols; ++u) p[u] += n[u] * std::sqrt(read2 + k * std::max(p[u], 0.0f));
      }
    } else {
      cv::RNG cv_rng(scene_seed);
      cv_rng.fill(noise, cv::RNG::NORMAL, 0.0, settings.noise_sigma);
      f += noise;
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
