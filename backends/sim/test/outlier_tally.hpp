#pragma once
// The improved method's leg fusion against the simulator's outliers inside the detection
// region (fusion.leg_consistency, docs/improved-method.md "Outliers inside the detection
// region"): how many outliers of each kind reach a leg's fix with the rules off and on, and
// how many true detections the rules drop. The realistic world of the scenario (calibration
// errors, gait variability, outliers), the robot following the true pelvis. Shared by
// fusion_outliers_test.cpp and the tuning-set sweep (bench/fusion_outlier_sweep.cpp).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "canefollow/fusion/leg_fusion.hpp"
#include "canefollow/fusion/types.hpp"
#include "canefollow/perception/pose.hpp"
#include "canefollow/sim/geometric_cameras.hpp"
#include "canefollow/sim/world.hpp"
#include "follower.hpp"

namespace canefollow::sim::testing {

// Per fusion variant: outliers of each kind that reached their claimed leg's fix, true
// detections that the variant dropped although the rules-off variant used them.
struct Tally {
  std::array<int, 3> candidates{};
  std::array<int, 3> reached{};
  int true_used = 0;
  int true_dropped = 0;  // verdict on_other_leg / inconsistent / moved to the other leg
};

struct Variant {
  const char* name;
  Config cfg;
};

// One trial of `scenario` (realistic world), subject and seed, the first t_max_s seconds.
inline std::vector<Tally> run_trial(const std::string& scenario, const std::string& subject,
                                    std::uint64_t seed, double t_max_s,
                                    const std::vector<Variant>& variants) {
  const std::string dir = std::string(CANEFOLLOW_SOURCE_DIR) + "/scenarios";
  Scenario sc = load_scenario(scenario, dir);
  const Config& cfg = variants.front().cfg;
  SimWorld w(cfg, sc, subject_by_name(subject), Ground::kAsphalt, seed);
  std::vector<LegFusion> fusions;
  for (const Variant& v : variants) fusions.emplace_back(v.cfg);
  std::vector<Tally> tally(variants.size());
  std::vector<CameraFrame> frames;
  std::vector<TagPose> poses;
  std::vector<int> kind_of_pose;
  std::vector<double> last_capture(cfg.cameras.size(), -1.0);
  const double t_end = std::min(w.duration_s(), t_max_s);
  for (int i = 1; w.time_s() < t_end && !w.done(); ++i) {
    w.step(0.002, testing::truth_follower(w, cfg));
    if (i % 4 != 0) continue;  // 125 Hz reads
    w.read_cameras(w.time_s(), frames);
    poses.clear();
    kind_of_pose.clear();
    double t_capture = -1.0;
    for (std::size_t f = 0; f < frames.size(); ++f) {
      const CameraFrame& fr = frames[f];
      const auto cam = static_cast<std::size_t>(fr.camera);
      if (fr.t_capture_s <= last_capture[cam]) continue;  // a repeated frame
      last_capture[cam] = fr.t_capture_s;
      t_capture = std::max(t_capture, fr.t_capture_s);
      for (std::size_t d = 0; d < fr.detections.size(); ++d) {
        int kind = -1;
        for (const OutlierMark& m : w.cameras().last_outliers()) {
          if (m.frame == static_cast<int>(f) && m.detection == static_cast<int>(d)) {
            kind = static_cast<int>(m.kind);
          }
        }
        poses.push_back(solve_tag_pose(fr.detections[d], cfg.cameras[cam], cfg.tags.size_m));
        kind_of_pose.push_back(kind);
      }
    }
    if (t_capture < 0.0) continue;
    const SceneSnapshot& scene = w.scene_history().at_or_before(t_capture);
    const Pose3& X = scene.X_world_body;
    const Pose2 X_odom_body{X.translation().x(), X.translation().y(),
                            std::atan2(X.linear()(1, 0), X.linear()(0, 0))};
    std::vector<const FusionOutput*> outs;
    for (LegFusion& fu : fusions) outs.push_back(&fu.update(t_capture, poses, &X_odom_body));
    for (std::size_t v = 0; v < variants.size(); ++v) {
      const FusionOutput& out = *outs[v];
      Tally& t = tally[v];
      for (std::size_t r = 0; r < out.detections.size(); ++r) {
        const DetectionRecord& rec = out.detections[r];
        const Leg claimed = assign_tag(rec.tag_id, cfg.tags).leg;
        const int kind = kind_of_pose[r];
        if (kind >= 0) {
          ++t.candidates[static_cast<std::size_t>(kind)];
          // A wrong-leg tag given to the leg it shows is the right use of it.
          if (rec.used && rec.leg == claimed) ++t.reached[static_cast<std::size_t>(kind)];
        } else if (claimed != Leg::kNone) {
          const DetectionRecord& base = outs[0]->detections[r];
          if (base.used) {
            ++t.true_used;
            if (!rec.used || rec.leg != claimed) ++t.true_dropped;
          }
        }
      }
    }
  }
  return tally;
}

// The improved method's fusion with fusion.leg_consistency off and on (with the given
// fusion.max_tag_residual_px; 0 is the default, off).
inline std::vector<Variant> variants_off_on(double max_tag_residual_px = 0.0) {
  Config off = default_config();
  off.method = Method::kImproved;
  off.fusion.leg_consistency = Switch::kOff;
  Config on = off;
  on.fusion.leg_consistency = Switch::kOn;
  on.fusion.max_tag_residual_px = max_tag_residual_px;
  return {{"off", off}, {"on", on}};
}

inline void print(const char* what, const std::vector<Variant>& variants,
                  const std::vector<Tally>& tally) {
  for (std::size_t v = 0; v < variants.size(); ++v) {
    const Tally& t = tally[v];
    std::printf(
        "%s %-4s occluded_corner %d/%d wrong_leg %d/%d pulled_corner %d/%d reach the fusion; "
        "true dropped %d/%d\n",
        what, variants[v].name, t.reached[0], t.candidates[0], t.reached[1], t.candidates[1],
        t.reached[2], t.candidates[2], t.true_dropped, t.true_used);
  }
}

}  // namespace canefollow::sim::testing
