#include "canefollow/sim/person.hpp"

#include <algorithm>
#include <cmath>

#include "person_internal.hpp"

namespace canefollow::sim {

namespace {

using person_detail::frac;
using person_detail::kFastestPhase;
using person_detail::kLeft;
using person_detail::kRight;

// Below this commanded speed the person stands (m/s).
constexpr double kStandSpeedMps = 0.05;

// The ankle joint is about 4 cm behind the mid-foot centre of pressure that the centre of
// mass passes over at mid-stance (foot length 0.152 H, ankle 0.05-0.06 m ahead of the heel,
// Winter 2009): 0.065 x a 0.62 m step. An estimate.
constexpr double kAnkleBehindComPerStep = 0.065;

// Gait variability's generator: the person's seed XOR this constant (the fractional part of
// sqrt(2)'s digits, any fixed constant would do).
constexpr std::uint64_t kVariabilitySeedXor = 0x6a09e667f3bcc909ull;

// Variance of three cascaded first-order stages against one (white noise in): 3/8.
constexpr double kThreeStageVarianceRatio = 0.375;

double clamped_normal(std::mt19937& rng, std::normal_distribution<double>& n01) {
  return std::clamp(n01(rng), -3.0, 3.0);
}

}  // namespace

Person::Person(const Subject& subject, const Path& path, const PersonOptions& options,
               std::uint64_t seed)
    : subject_(subject),
      path_(path),
      options_(options),
      rng_(static_cast<std::mt19937::result_type>(seed ^ (seed >> 32))),
      var_rng_(static_cast<std::mt19937::result_type>((seed ^ kVariabilitySeedXor) ^
                                                      ((seed ^ kVariabilitySeedXor) >> 32))) {
  if (options_.variability.stride) {
    auto extra = [](double total, double part) {
      return std::sqrt(std::max(0.0, total * total - part * part));
    };
    stride_time_extra_cv_ = extra(subject_.stride_time_cv_total, subject_.stride_time_cv);
    step_width_extra_sd_m_ = extra(subject_.step_width_sd_total_m, subject_.step_width_sd_m);
  }
  gait_speed_ = 1.0;
  gait_ = gait_parameters(subject_, gait_speed_);
  const double z_ground = path_.at(0.0).z_m;
  for (int leg = 0; leg < 2; ++leg) {
    const double left_m = (leg == kLeft ? 0.5 : -0.5) * subject_.step_width_m;
    const Vec2 p = path_.offset_point(0.0, left_m);
    Foot& f = feet_[static_cast<std::size_t>(leg)];
    f.p_hold = Vec3(p.x(), p.y(), z_ground + subject_.ankle_height_m);
    f.p_from = f.p_to = f.p_hold;
    f.s_to = 0.0;
    f.stance = true;
  }
  update_state();
}

double Person::leg_phase(int leg) const {
  return frac(leg == kRight ? phase_ : phase_ - 0.5);
}

double Person::walking_factor() const {
  // How far into the walking gait the person is: 0 standing, sqrt(speed / gait speed) while
  // speeding up or slowing down (scales the leg's excursions), 1 at a steady pace.
  return mode_ == PersonMode::kStanding
             ? 0.0
             : std::sqrt(std::clamp(speed_ / std::max(gait_speed_, 1e-9), 0.0, 1.0));
}

void Person::plan_swing(int leg) {
  Foot& f = feet_[static_cast<std::size_t>(leg)];
  const double beta = gait_.stance_fraction;
  // The foot leaves the floor where and as fast as the heel rise left its ankle.
  double pitch_unused = 0.0;
  stance_ankle(f, beta, walking_factor(), f.p_from, f.v_from, pitch_unused);
  f.stance = false;
  const double t_swing = (1.0 - beta) * gait_.stride_time_s * stride_time_factor_;
  double s_to = 0.0;
  if (mode_ == PersonMode::kStopping) {
    // Gait termination: the remaining steps land at the stopping point, feet side by side.
    s_to = s_final_;
  } else {
    const double v_pred = 0.5 * (speed_ + std::max(speed_cmd_, speed_));
    // The pelvis covers this stride at its own speed (gait variability).
    const double v_pelvis =
        options_.variability.stride_speed ? v_pred * stride_speed_factor_ : v_pred;
    const double s_hs = s_ + v_pelvis * t_swing;
    // Foot placement: the centre of mass passes over the stance foot at mid-stance (the
    // inverted pendulum), i.e. half the stance time (stance_fraction x stride time / 2 =
    // stance_fraction x step time) after heel strike; the landing point is thus
    // stance_fraction x step length ahead of the centre of mass. The centre of pressure
    // under the centre of mass lies on average at the mid-foot, a few cm ahead of the ankle
    // joint: the ankle lands kAnkleBehindComPerStep x L behind that point.
    const double step_m = std::sqrt(60.0 * v_pred * subject_.walk_ratio_m_per_spm);
    s_to = s_hs + (beta - kAnkleBehindComPerStep) * step_m *
                      (1.0 + subject_.step_length_cv * clamped_normal(rng_, n01_));
    s_to = std::min(s_to, path_.length_m());
  }
  const double side = leg == kLeft ? 1.0 : -1.0;
  double left_m = side * 0.5 * subject_.step_width_m +
                  subject_.step_width_sd_m / std::sqrt(2.0) * clamped_normal(rng_, n01_);
  if (options_.variability.stride) {
    left_m += step_width_extra_sd_m_ / std::sqrt(2.0) * clamped_normal(var_rng_, var_n01_);
  }
  // The foot lands beside the wandering walking line.
  if (options_.variability.wander) left_m += wander_at(s_to);
  const PathPoint pp = path_.at(s_to);
  Vec2 p = pp.p_world_m + left_m * Vec2(-std::sin(pp.heading_rad), std::cos(pp.heading_rad));
  // A stumble's recovery step goes where the body lurched.
  const double h = state_.X_world_pelvis.theta;
  p += Vec2(std::cos(h) * lurch_m_.x() - std::sin(h) * lurch_m_.y(),
            std::sin(h) * lurch_m_.x() + std::cos(h) * lurch_m_.y());
  f.p_to = Vec3(p.x(), p.y(), pp.z_m + subject_.ankle_height_m);
  f.s_to = s_to;
}

void Person::land(int leg) {
  Foot& f = feet_[static_cast<std::size_t>(leg)];
  f.p_hold = f.p_to;
  f.stance = true;
}

bool Person::finished() const {
  return mode_ == PersonMode::kStanding && remaining_m() < 0.05;
}

void Person::step(double dt_s, double speed_cmd_mps, const Vec2& lurch_m, double cadence_gain) {
  t_ += dt_s;
  lurch_m_ = lurch_m;
  speed_cmd_ = std::max(0.0, speed_cmd_mps);
  const double t_step_s = 0.5 * gait_.stride_time_s;

  if (mode_ == PersonMode::kStanding) {
    if (speed_cmd_ > kStandSpeedMps && remaining_m() > 0.5) {
      // Gait initiation: the right leg swings first, the left is in early stance.
      mode_ = PersonMode::kWalking;
      gait_speed_ = speed_cmd_;
      gait_ = gait_parameters(subject_, gait_speed_);
      phase_ = std::floor(phase_) + 1.0 + gait_.stance_fraction;
      plan_swing(kRight);
    } else {
      update_state();
      return;
    }
  }

  if (mode_ == PersonMode::kStopping && speed_cmd_ > kStandSpeedMps &&
      path_.length_m() - s_final_ > 0.5) {
    mode_ = PersonMode::kWalking;  // resumes before coming to rest
  }
  if (mode_ == PersonMode::kWalking) {
    const double stop_distance = 0.5 * speed_ * t_step_s * subject_.stop_steps;
    if (speed_cmd_ <= kStandSpeedMps) {
      // Decelerate to rest over about one step.
      mode_ = PersonMode::kStopping;
      s_final_ = std::min(s_ + std::max(stop_distance, 0.02), path_.length_m());
    } else if (remaining_m() <= stop_distance + 1e-3) {
      mode_ = PersonMode::kStopping;
      s_final_ = path_.length_m();
    } else {
      // Speed changes within about one step (gait initiation reaches steady speed in 1-2
      // steps: Jian et al., Gait & Posture 1993).
      const double a = std::max(speed_cmd_, speed_) / t_step_s;
      speed_ += std::clamp(speed_cmd_ - speed_, -a * dt_s, a * dt_s);
      const double target_gait_speed = std::max(speed_, speed_cmd_);
      if (std::abs(target_gait_speed - gait_speed_) > 1e-6) {
        gait_speed_ = target_gait_speed;
        gait_ = gait_parameters(subject_, gait_speed_);
      }
    }
  }
  if (mode_ == PersonMode::kStopping) {
    const double left = s_final_ - s_;
    if (left <= 1e-4) {
      speed_ = 0.0;
    } else {
      const double a = speed_ * speed_ / (2.0 * left);
      speed_ = std::max(0.0, speed_ - a * dt_s);
      if (speed_ < 1e-3) speed_ = std::min(left / dt_s, 0.05);  // creep the last millimetres
    }
  }

  // Pelvis progress with the step-frequency speed fluctuation.
  const double amp = std::sqrt(std::clamp(speed_ / gait_speed_, 0.0, 1.0));
  const double fluct =
      gait_.speed_fluctuation * amp * std::cos(4.0 * kPi * (phase_ - kFastestPhase));
  const double s_before = s_;
  const bool stride_speed = options_.variability.stride_speed && mode_ == PersonMode::kWalking;
  if (stride_speed) {
    s_ += speed_ * stride_speed_factor_ * (1.0 + fluct) * dt_s;
  } else {
    s_ += speed_ * (1.0 + fluct) * dt_s;
  }
  if (mode_ == PersonMode::kStopping) s_ = std::min(s_, s_final_);
  if (options_.treadmill) {
    // The belt carries the stride's own speed, so the person stays near the start.
    belt_m_ += stride_speed ? speed_ * stride_speed_factor_ * dt_s : speed_ * dt_s;
  }
  if (options_.variability.wander) advance_wander(s_ - s_before);

  // Stride phase; toe-offs plan the swing, heel strikes plant the foot.
  const double old_phase = phase_;
  phase_rate_per_s_ = cadence_gain / (gait_.stride_time_s * stride_time_factor_);
  phase_ += phase_rate_per_s_ * dt_s;
  const double beta = gait_.stance_fraction;
  for (int leg = 0; leg < 2; ++leg) {
    const double offset = leg == kRight ? 0.0 : 0.5;
    Foot& f = feet_[static_cast<std::size_t>(leg)];
    if (std::floor(phase_ - offset) != std::floor(old_phase - offset) && !f.stance) {
      land(leg);
      if (leg == kRight) {
        stride_time_factor_ = 1.0 + subject_.stride_time_cv * clamped_normal(rng_, n01_);
        if (options_.variability.stride) {
          stride_time_factor_ += stride_time_extra_cv_ * clamped_normal(var_rng_, var_n01_);
        }
        if (options_.variability.stride_speed) {
          // Stride length drawn independently of the stride time: the pelvis's speed over
          // the stride is their ratio.
          stride_speed_factor_ =
              (1.0 + subject_.stride_length_cv * clamped_normal(var_rng_, var_n01_)) /
              stride_time_factor_;
        }
      }
    }
    if (std::floor(phase_ - offset - beta) != std::floor(old_phase - offset - beta) && f.stance) {
      plan_swing(leg);
    }
  }

  if (mode_ == PersonMode::kStopping && speed_ == 0.0 && feet_[0].stance && feet_[1].stance &&
      std::abs(feet_[0].s_to - s_final_) < 0.02 && std::abs(feet_[1].s_to - s_final_) < 0.02) {
    mode_ = PersonMode::kStanding;
  }
  update_state();
}

void Person::advance_wander(double ds_m) {
  if (!(ds_m > 0.0)) return;
  // Three first-order stages in arc length, each of length lambda, driven by white noise: the
  // first stage an exact Ornstein-Uhlenbeck step, scaled so the third has the subject's SD.
  const double lambda = std::max(subject_.wander_length_strides * 2.0 * gait_.step_length_m, 0.1);
  const double a = std::exp(-ds_m / lambda);
  const double sd1 = subject_.wander_sd_m / std::sqrt(kThreeStageVarianceRatio);
  wander_m_[0] =
      a * wander_m_[0] + std::sqrt(1.0 - a * a) * sd1 * clamped_normal(var_rng_, var_n01_);
  wander_m_[1] = a * wander_m_[1] + (1.0 - a) * wander_m_[0];
  wander_m_[2] = a * wander_m_[2] + (1.0 - a) * wander_m_[1];
}

double Person::wander_at(double s_m) const {
  const double lambda = std::max(subject_.wander_length_strides * 2.0 * gait_.step_length_m, 0.1);
  // d(offset)/ds of the third stage is (second - third) / lambda.
  return wander_m_[2] + (wander_m_[1] - wander_m_[2]) / lambda * (s_m - s_);
}

double Person::wander_heading_rad() const {
  const double lambda = std::max(subject_.wander_length_strides * 2.0 * gait_.step_length_m, 0.1);
  return std::atan((wander_m_[1] - wander_m_[2]) / lambda);
}

}  // namespace canefollow::sim
