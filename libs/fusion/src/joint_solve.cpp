#include "canefollow/fusion/joint_solve.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace canefollow {

bool CornerSet::add(const CornerObservation& c) {
  if (size >= kCapacity) return false;
  corners[static_cast<std::size_t>(size++)] = c;
  return true;
}

namespace {

Mat3 skew(const Vec3& v) {
  Mat3 m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

}  // namespace

bool corner_residual(const CornerObservation& c, const Pose3& X_body_leg, Vec2& r,
                     CornerJacobian* J) {
  const Vec3 Rp = X_body_leg.linear() * c.p_leg_corner;
  const Vec3 p_body = Rp + X_body_leg.translation();
  const Vec3 p_cam = c.X_cam_body * p_body;
  if (!(p_cam.z() > 1e-6)) return false;
  const double inv_z = 1.0 / p_cam.z();
  r = Vec2(p_cam.x() * inv_z - c.uv_normalized.x(), p_cam.y() * inv_z - c.uv_normalized.y());
  if (J == nullptr) return true;
  Eigen::Matrix<double, 2, 3> J_uv_pcam;
  J_uv_pcam << inv_z, 0.0, -p_cam.x() * inv_z * inv_z, 0.0, inv_z, -p_cam.y() * inv_z * inv_z;
  const Eigen::Matrix<double, 2, 3> J_uv_pbody = J_uv_pcam * c.X_cam_body.linear();
  J->leftCols<3>() = -J_uv_pbody * skew(Rp);  // d p_body / d omega = -[R p]x
  J->rightCols<3>() = J_uv_pbody;             // d p_body / d delta_t = I
  return true;
}

namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

constexpr double kBehindPenalty = 1.0;  // residual of a corner behind a camera

// Cost, and optionally the normal equations H = J^T J, g = J^T r. Unknowns
// [omega, delta_t]: R <- exp(omega) R, t <- t + delta_t.
double evaluate(const CornerSet& set, const Pose3& X_body_leg, Mat6* H, Vec6* g) {
  double cost = 0.0;
  if (H != nullptr) H->setZero();
  if (g != nullptr) g->setZero();
  const bool normal_equations = H != nullptr && g != nullptr;
  for (int i = 0; i < set.size; ++i) {
    const CornerObservation& c = set.corners[static_cast<std::size_t>(i)];
    Vec2 r;
    CornerJacobian J;
    if (!corner_residual(c, X_body_leg, r, normal_equations ? &J : nullptr)) {
      cost += 2.0 * kBehindPenalty * kBehindPenalty;
      continue;
    }
    cost += r.squaredNorm();
    if (!normal_equations) continue;
    *H += J.transpose() * J;
    *g += J.transpose() * r;
  }
  return cost;
}

Pose3 apply(const Pose3& X, const Vec6& delta) {
  Pose3 out = X;
  const Vec3 omega = delta.head<3>();
  const double angle = omega.norm();
  if (angle > 0.0)
    out.linear() = Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix() * X.linear();
  out.translation() += delta.tail<3>();
  return out;
}

}  // namespace

JointSolveResult joint_solve_leg(const CornerSet& corners, const Pose3& X_body_leg_init,
                                 int max_iterations) {
  JointSolveResult result;
  result.X_body_leg = X_body_leg_init;
  if (corners.size < 3) {
    result.rms_normalized = std::sqrt(evaluate(corners, X_body_leg_init, nullptr, nullptr) /
                                      std::max(1, 2 * corners.size));
    return result;
  }
  Pose3 X = X_body_leg_init;
  Mat6 H;
  Vec6 g;
  double cost = evaluate(corners, X, &H, &g);
  double lambda = 1e-3;
  for (int it = 0; it < max_iterations; ++it) {
    result.iterations = it + 1;
    Mat6 A = H;
    A.diagonal() += lambda * H.diagonal() + Vec6::Constant(1e-12);
    const Vec6 delta = A.ldlt().solve(-g);
    if (!delta.allFinite()) break;
    const Pose3 X_new = apply(X, delta);
    Mat6 H_new;
    Vec6 g_new;
    const double cost_new = evaluate(corners, X_new, &H_new, &g_new);
    if (cost_new < cost) {
      X = X_new;
      const bool small_step = delta.norm() < 1e-10;
      const bool small_gain = cost - cost_new < 1e-16 + 1e-12 * cost;
      cost = cost_new;
      H = H_new;
      g = g_new;
      lambda = std::max(lambda * 0.1, 1e-9);
      if (small_step || small_gain) {
        result.converged = true;
        break;
      }
    } else {
      lambda *= 10.0;
      if (lambda > 1e8) {
        result.converged = true;  // no descent left: at a minimum to numerical precision
        break;
      }
    }
  }
  // Re-orthonormalise the rotation against rounding drift.
  X.linear() = Eigen::Quaterniond(X.linear()).normalized().toRotationMatrix();
  result.X_body_leg = X;
  result.rms_normalized = std::sqrt(cost / (2.0 * corners.size));
  return result;
}

}  // namespace canefollow
