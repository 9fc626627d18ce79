#pragma once
// The one entry point of fusion: per-tag poses of every camera in, leg states and the filtered
// person position P_hc out (spec/system.md sections 3 and 5). Both methods run through here,
// switched by Config::method and the finer Config::fusion switches.
#include <array>
#include <span>
#include <vector>

#include "canefollow/config/config.hpp"
#include "canefollow/fusion/butterworth.hpp"
#include "canefollow/fusion/joint_solve.hpp"
#include "canefollow/fusion/leg_kalman.hpp"
#include "canefollow/fusion/occlusion.hpp"
#include "canefollow/fusion/types.hpp"
#include "canefollow/perception/types.hpp"

namespace canefollow {

/// One (camera, tag) detection's fate (a row of detections.csv, spec/interfaces.md).
struct DetectionRecord {
  int camera = -1;
  int tag_id = -1;
  Leg leg = Leg::kNone;
  bool used = false;
  DetectionVerdict verdict = DetectionVerdict::kUsed;
  int solution = -1;                     // which IPPE solution was kept (-1: none)
  Pose3 X_body_tag = Pose3::Identity();  // of the kept solution (solutions[0] if none kept)
  double reproj_err_px = 0.0;            // of that solution
  double decision_margin = 0.0;
};

struct LegEstimate {
  Pose2 z;  // body frame; NaN while lost
  LegSource source = LegSource::kLost;
  int n_used = 0;  // (camera, tag) detections that entered this tick's fix
  Vec3 velocity;   // [vx, vy, omega] in m/s, rad/s; NaN when unknown
  // track_ankles: body-frame xy from the calf axis at the attachment to the ankle, along the
  // axis of the latest fix (held while the leg is unseen; zero before the first fix).
  Vec2 p_ankle_offset = Vec2::Zero();
};

struct FusionOutput {
  double t_s = 0.0;
  std::array<LegEstimate, 2> legs{};  // indexed by Leg::kLeft, Leg::kRight
  std::vector<DetectionRecord> detections;
  Pose2 P_hc_raw;  // eq. 11; NaN until both legs have a state
  // P_hc_raw moved to the ankles' midpoint (track_ankles; else = P_hc_raw); its theta (the
  // tracker's heading fix) the observed leg's yaw when only one leg's yaw is observed and the
  // other's contradicts it by more than 20 deg, else P_hc_raw's.
  Pose2 P_ankles_raw;
  Pose2 P_hc_filtered;   // Butterworth low-pass of P_hc_raw (theta unwrapped first)
  Vec3 person_velocity;  // body frame [vx, vy, omega] (m/s, rad/s); NaN when unknown
  // This tick brought a leg fix that constrains the leg's heading: two tags of its attachment
  // or one tag from two cameras. One tag seen by one camera does not: near a frontal view the
  // planar pose ambiguity leaves its orientation free by tens of degrees at sub-pixel
  // reprojection error.
  bool yaw_observed = false;
  bool valid() const { return is_finite(P_hc_filtered); }
  const LegEstimate& leg(Leg l) const { return legs[static_cast<std::size_t>(l)]; }
};

/// The resolved switches of one configuration.
struct FusionSwitches {
  bool joint_solve = false;
  bool circular_mean = false;
  bool reject_flip = false;
  bool kalman = false;
  bool track_ankles = false;
  bool legs_in_odom = false;
  bool leg_consistency = false;
  static FusionSwitches from(const Config& cfg);
};

class LegFusion {
 public:
  /// Copies what it needs from cfg, as validate() allows it (the filter's and fusion's ranges
  /// are asserted in debug builds).
  explicit LegFusion(const Config& cfg);

  /// One tick at time t_s with every camera's tag poses (from solve_tag_pose; a missed
  /// (camera, tag) pair is simply absent). Returns a reference to internal storage, valid
  /// until the next call. Does not throw.
  /// `X_odom_body`: the robot's odometry pose at t_s, used by legs_in_odom (else ignored; the
  /// leg filters then run in the body frame).
  const FusionOutput& update(double t_s, std::span<const TagPose> poses,
                             const Pose2* X_odom_body = nullptr);

  void reset();
  const FusionSwitches& switches() const { return sw_; }

  /// Eq. 2 and eqs. 3-4 for one detection: X_body_leg from a pose solution.
  Pose3 X_body_leg_of(const TagPose& pose, int solution) const;

  /// reject_flip: which solution of `pose` to keep (-1: both inconsistent with the leg
  /// geometry). A solution must put the tag facing its camera and the calf within
  /// max_leg_tilt_deg of vertical; of two valid ones the one nearer `reference` (the leg's
  /// predicted state, if any) is kept, else the lower reprojection error.
  int select_solution(const TagPose& pose, const Pose2* reference) const;

 private:
  struct LegTick {
    std::array<int, 16> records{};  // indices of used detections (records match poses 1:1)
    int n = 0;
  };
  /// The leg's fix of this tick (eqs. 5-8, or the joint solve) and the calf axis' unit vector
  /// (body frame, pointing up the calf) of that fix.
  /// leg_consistency: of the tags one camera sees of the leg (two or more), one whose corners'
  /// RMS reprojection error at that camera's joint solve exceeds fusion.max_tag_residual_px
  /// is dropped from `tick` (its record marked kInconsistent) and
  /// the leg solved again without it.
  bool fuse_leg_measurement(Leg leg, LegTick& tick, std::span<const TagPose> poses, Pose2& z,
                            Vec3& calf_axis);
  /// leg_consistency: a used detection whose leg position lies within
  /// fusion.min_leg_separation_m of the other leg's (this frame's detections of it, or its
  /// track) and nearer the other leg's track than its own goes to the other leg's tick.
  void separate_legs(std::array<LegTick, 2>& ticks, std::span<const TagPose> poses,
                     const std::array<Pose2, 2>& reference,
                     const std::array<bool, 2>& have_reference);
  /// True when the tick's detections of a leg constrain its heading: two tags of the
  /// attachment (not coplanar) or one tag from two cameras. One tag seen by one camera does
  /// not (the planar pose ambiguity).
  bool yaw_observable(const LegTick& tick) const;
  CornerSet corners_;
  CornerSet camera_corners_;  // leg_consistency: one camera's corners of a leg

  Config cfg_;
  FusionSwitches sw_;
  std::vector<Pose3> X_body_cam_;
  std::array<std::array<Pose3, 2>, 2> X_tag_leg_{};  // [leg][slot]
  std::array<std::array<Pose3, 2>, 2> X_leg_tag_{};
  OcclusionParams occlusion_;
  std::array<LegWindow, 2> windows_{};
  std::array<LegKalman, 2> kalman_;
  std::array<Vec2, 2> ankle_offset_{Vec2::Zero(), Vec2::Zero()};
  ButterworthDesign design_;
  std::array<ButterworthFilter, 3> lowpass_;
  double theta_unwrapped_ = 0.0;
  bool have_filtered_ = false;
  double t_prev_s_ = 0.0;
  Pose2 filtered_prev_;
  FusionOutput out_;
};

}  // namespace canefollow
