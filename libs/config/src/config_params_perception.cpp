// The rows of tags.*, detector.*, attachment.*, person.* and detection_region.*, with the
// rules between the tag keys.
#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include "config_params.hpp"

namespace canefollow::config_detail {

namespace {

/// The AprilTag 3 families (apriltag/tag*.h of libapriltag 3.3).
constexpr std::array<const char*, 8> kTagFamilies{
    "tag36h11",       "tag25h9",          "tag16h5",          "tagCircle21h7",
    "tagCircle49h12", "tagStandard41h12", "tagStandard52h13", "tagCustom48h12"};

auto tag_family() {
  std::string allowed;
  for (const char* f : kTagFamilies) allowed += (allowed.empty() ? "" : ", ") + std::string(f);
  return Rule{"one of: " + allowed, [allowed](const auto&, const std::string& v) -> Why {
                for (const char* f : kTagFamilies) {
                  if (v == f) return std::nullopt;
                }
                return "is not an AprilTag family (allowed: " + allowed + ")";
              }};
}

/// The ids of one leg's two tags (t0, t1 or t2, t3): exactly 2, distinct, >= 0, and none
/// shared with `other` (the other leg's ids; null for the first leg).
template <class Other>
auto leg_ids(Other other, const char* other_key) {
  return Rule{std::string("2 distinct ids >= 0, none in ") + other_key,
              [other, other_key](const Config& c, const std::vector<int>& ids) -> Why {
                if (ids.size() != 2) {
                  return "must have exactly 2 ids (the leg's two tags), got " +
                         std::to_string(ids.size());
                }
                if (ids[0] < 0 || ids[1] < 0) return "must be ids >= 0";
                if (ids[0] == ids[1]) return "lists id " + std::to_string(ids[0]) + " twice";
                const std::vector<int>& others = other(c);
                for (int id : ids) {
                  if (std::find(others.begin(), others.end(), id) != others.end()) {
                    return "shares id " + std::to_string(id) + " with " + other_key + " = " +
                           Codec<std::vector<int>>::text(others) + "; a tag is on one leg only";
                  }
                }
                return std::nullopt;
              }};
}

}  // namespace

void add_perception_params(Table<Config>& t) {
  using Owner = Config;
  const Table<Config> rows{
      CF_PARAM(tags.family, tag_family(), "AprilTag family"),
      CF_PARAM(tags.size_m, in_range(0.005, 1),
               "edge of the tag's black square (the AprilTag library's tagsize), m"),
      CF_PARAM(tags.left_ids,
               leg_ids(
                   [](const Config& c) -> auto& { return c.tags.right_ids; }, "tags.right_ids"),
               "ids of t0, t1 on the left calf (eqs. 3-4)"),
      CF_PARAM(tags.right_ids,
               leg_ids(
                   [](const Config& c) -> auto& { return c.tags.left_ids; }, "tags.left_ids"),
               "ids of t2, t3 on the right calf (eqs. 3-4)"),
      CF_PARAM(detector.decimate, in_range(1, 8),
               "apriltag quad_decimate: quads are found in an image decimated by this factor"),
      CF_PARAM(detector.blur_sigma, in_range(0, 10),
               "apriltag quad_sigma: Gaussian blur of the segmentation image (the wrapper "
               "refuses the library's negative sharpening), px"),
      CF_PARAM(detector.threads, in_range(1, 64), "apriltag nthreads"),
      CF_PARAM(detector.refine_edges, any_value(),
               "apriltag refine_edges: snap the quad edges to strong gradients"),
      CF_PARAM(detector.sharpening, in_range(0, 10), "apriltag decode_sharpening"),
      CF_PARAM(detector.max_hamming, in_range(0, 2),
               "detections with more corrected bits are dropped, bits"),
      CF_PARAM(detector.min_decision_margin, in_range(0, 255),
               "detections with a lower decision margin are dropped"),
      CF_PARAM(detector.sensor_noise_grey, in_range(0, 30),
               "the camera's sensor noise (rms); min_white_black_diff follows it: max(5, "
               "round(7 x this)); 2 is the simulator's image-mode noise, grey levels"),
      CF_PARAM(detector.min_white_black_diff, in_range(0, 255),
               "apriltag qtp.min_white_black_diff: a tile whose neighbourhood's range is below "
               "it is uniform (0: from detector.sensor_noise_grey), grey levels"),
      CF_PARAM(detector.min_cluster_pixels, in_range(0, 10000),
               "apriltag qtp.min_cluster_pixels: quads of fewer pixels are rejected"),
      CF_PARAM(detector.max_nmaxima, in_range(4, 100),
               "apriltag qtp.max_nmaxima: corner candidates considered per cluster"),
      CF_PARAM(detector.critical_angle_deg, in_range(0, 80),
               "apriltag qtp.critical_rad: quads with a corner angle this close to 0 or 180 "
               "are rejected, deg"),
      CF_PARAM(detector.max_line_fit_mse, in_range(0, 1000),
               "apriltag qtp.max_line_fit_mse: quads whose edge fits are worse are rejected, "
               "px^2"),
      CF_PARAM(detector.deglitch, any_value(),
               "apriltag qtp.deglitch: clean the thresholded image morphologically (for very "
               "noisy images)"),
      CF_PARAM(detector.tracking, any_value(),
               "tracking detection: windows around the predicted legs at decimate 1, full "
               "searches in turn (auto: on for the improved method, off for the paper's)"),
      CF_PARAM(detector.full_search_hz, in_range(0.01, 1000),
               "tracking: each camera's full-frame search rate while both legs are tracked "
               "(every tick, cameras in turn, while a leg is lost), Hz"),
      CF_PARAM(detector.window_px, in_range(32, 4096), "tracking: a window's smallest side, px"),
      CF_PARAM(detector.workers, in_range(1, 16),
               "threads detecting a tick's frames side by side, one detector each, the loop's "
               "thread one of them (1: the loop's thread alone; the robot: its cores, or one "
               "less to leave the cameras' decoding a core), threads"),
      CF_PARAM(attachment.l_t_m, in_range(0.001, 0.2), "eqs. 3-4 l_t: attachment size, m"),
      CF_PARAM(attachment.d_t_m, in_range(0.001, 0.2), "eqs. 3-4 d_t: attachment size, m"),
      CF_PARAM(person.calf_radius_m, in_range(0.01, 0.2),
               "eqs. 3-4 l_l: calf radius at tag height, m"),
      CF_PARAM(person.ankle_below_tag_m, in_range(0.01, 1),
               "fusion.track_ankles: distance along the calf axis from the tag attachment down "
               "to the ankle joint (tag height minus ankle height), m"),
      CF_PARAM(detection_region.x_m, ordered_within(-5, 5),
               "eq. 2 region R1 along body x: tags outside are dropped, m"),
      CF_PARAM(detection_region.y_m, ordered_within(-5, 5),
               "R1 along body y, for side right (mirrored for side left), m"),
      CF_PARAM(detection_region.z_m, ordered_within(-5, 5), "R1 along body z, m"),
  };
  t.insert(t.end(), rows.begin(), rows.end());
}

}  // namespace canefollow::config_detail
