// Eqs. 3-4: the tag-to-leg transforms. Expected values are the spec's printed matrices
// (spec/system.md section 3) and the geometry worked out there.
#include "canefollow/fusion/tag_to_leg.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace canefollow {
namespace {

constexpr double kCalfRadiusM = 0.050;
constexpr double kLtM = 0.0225;
constexpr double kDtM = 0.050;
constexpr double kS = kCalfRadiusM + kLtM;

Pose3 make(TagSlot slot, bool mirrored) {
  return X_tag_leg(slot, mirrored, kCalfRadiusM, kLtM, kDtM);
}

void expect_matrix_near(const Eigen::Matrix<double, 3, 4>& expected, const Pose3& X, double tol) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(X.linear()(r, c), expected(r, c), tol) << r << c;
    EXPECT_NEAR(X.translation()(r), expected(r, 3), tol) << r;
  }
}

TEST(TagToLeg, BothRotationsAreProperInBothSides) {
  for (bool mirrored : {false, true}) {
    for (TagSlot slot : {TagSlot::kFirst, TagSlot::kSecond}) {
      const Mat3 R = make(slot, mirrored).linear();
      EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
      EXPECT_NEAR((R.transpose() * R - Mat3::Identity()).norm(), 0.0, 1e-12);
    }
  }
}

TEST(TagToLeg, MatchesTheSpecsPrintedMatricesForSideRight) {
  // spec/system.md section 3, X_t0_legl and X_t1_legl (printed to 3 decimals).
  Eigen::Matrix<double, 3, 4> t0;
  t0 << 0.866, -0.5, 0, 0.5 * kS - kDtM,  //
      0, 0, -1, 0,                        //
      0.5, 0.866, 0, 0.866 * kS;
  Eigen::Matrix<double, 3, 4> t1;
  t1 << 0.866, 0.5, 0, -0.5 * kS + kDtM,  //
      0, 0, -1, 0,                        //
      -0.5, 0.866, 0, 0.866 * kS;
  expect_matrix_near(t0, make(TagSlot::kFirst, false), 1e-3);
  expect_matrix_near(t1, make(TagSlot::kSecond, false), 1e-3);
}

TEST(TagToLeg, MatchesTheSpecsPrintedMirroredMatricesForSideLeft) {
  // spec/system.md section 3, X_t0_legl' and X_t1_legl' (D X S).
  Eigen::Matrix<double, 3, 4> t0;
  t0 << -0.866, -0.5, 0, kDtM - 0.5 * kS,  //
      0, 0, -1, 0,                         //
      0.5, -0.866, 0, 0.866 * kS;
  Eigen::Matrix<double, 3, 4> t1;
  t1 << -0.866, 0.5, 0, 0.5 * kS - kDtM,  //
      0, 0, -1, 0,                        //
      -0.5, -0.866, 0, 0.866 * kS;
  expect_matrix_near(t0, make(TagSlot::kFirst, true), 1e-3);
  expect_matrix_near(t1, make(TagSlot::kSecond, true), 1e-3);
}

TEST(TagToLeg, LegZIsTheTagsMinusYThatIsUp) {
  for (bool mirrored : {false, true}) {
    for (TagSlot slot : {TagSlot::kFirst, TagSlot::kSecond}) {
      const Vec3 z_leg_in_tag = make(slot, mirrored).linear().col(2);
      EXPECT_NEAR((z_leg_in_tag - Vec3(0, -1, 0)).norm(), 0.0, 1e-12);
    }
  }
}

TEST(TagToLeg, TagCentresAre64MillimetresFromTheCalfAxis) {
  // spec: sqrt(s^2 - s d_t + d_t^2) with s = 72.5 mm, d_t = 50 mm: sqrt(5256.25 - 3625 +
  // 2500) mm = sqrt(4131.25) mm = 64.27 mm.
  const double expected_m = std::sqrt(kS * kS - kS * kDtM + kDtM * kDtM);
  EXPECT_NEAR(expected_m, 0.06427, 1e-5);
  for (bool mirrored : {false, true}) {
    for (TagSlot slot : {TagSlot::kFirst, TagSlot::kSecond}) {
      const Vec3 p_leg_tag = make(slot, mirrored).inverse().translation();
      EXPECT_NEAR(p_leg_tag.norm(), expected_m, 1e-12);
      EXPECT_NEAR(p_leg_tag.z(), 0.0, 1e-12);  // the tags sit at the leg frame's height
    }
  }
}

// The outward normal of a tag is its -z (z points into the tag), expressed in the leg frame.
Vec3 outward_normal_in_leg(TagSlot slot, bool mirrored) {
  return -(make(slot, mirrored).inverse().linear().col(2));
}

TEST(TagToLeg, SideRightT0FacesBackRightAndT1FrontRightSixtyDegreesApart) {
  const Vec3 n0 = outward_normal_in_leg(TagSlot::kFirst, false);
  const Vec3 n1 = outward_normal_in_leg(TagSlot::kSecond, false);
  // Back-right: -x and -y in the leg frame (x forward, y left); front-right: +x, -y.
  EXPECT_LT(n0.x(), 0.0);
  EXPECT_LT(n0.y(), 0.0);
  EXPECT_GT(n1.x(), 0.0);
  EXPECT_LT(n1.y(), 0.0);
  // Worked out from eq. 3: n0 = (-0.5, -0.866, 0), i.e. 240 deg; eq. 4: n1 = (0.5, -0.866, 0).
  EXPECT_NEAR(rad_to_deg(std::acos(n0.dot(n1))), 60.0, 1e-9);
  EXPECT_NEAR(n0.x(), -0.5, 1e-12);
  // Both tags on the right side of the leg (p_leg_tag.y < 0).
  EXPECT_LT(make(TagSlot::kFirst, false).inverse().translation().y(), 0.0);
  EXPECT_LT(make(TagSlot::kSecond, false).inverse().translation().y(), 0.0);
}

TEST(TagToLeg, SideLeftIsTheMirrorImageAcrossTheLegsXZPlane) {
  for (TagSlot slot : {TagSlot::kFirst, TagSlot::kSecond}) {
    const Vec3 n_right = outward_normal_in_leg(slot, false);
    const Vec3 n_left = outward_normal_in_leg(slot, true);
    EXPECT_NEAR(n_left.x(), n_right.x(), 1e-12);
    EXPECT_NEAR(n_left.y(), -n_right.y(), 1e-12);
    const Vec3 p_right = make(slot, false).inverse().translation();
    const Vec3 p_left = make(slot, true).inverse().translation();
    EXPECT_NEAR(p_left.x(), p_right.x(), 1e-12);
    EXPECT_NEAR(p_left.y(), -p_right.y(), 1e-12);
    EXPECT_GT(p_left.y(), 0.0);  // on the leg's left side, facing a robot on the user's left
  }
}

}  // namespace
}  // namespace canefollow
