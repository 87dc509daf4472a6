// MagnetometerFactor: the calibrated, tilt-compensated magnetometer against the heading at one
// knot (DESIGN.md, the magnetometer row of the factor graph):
//
//   c = S (m - b)                                    corrected field, body frame (x fwd, y right,
//                                                    z down)
//   h = [c_x cos th + c_y sin th sin ph + c_z sin th cos ph,  c_y cos ph - c_z sin ph]
//   r = W (h - B_h [cos(psi - D), -sin(psi - D)])
//
// m: raw field, gauss (mean over the knot's IMU samples); ph, th: roll and pitch, rad (the
// IMU's own attitude); psi: heading, rad, clockwise from true north; D: heading offset, rad
// (declination + mounting yaw: magnetic heading = psi - D); b = hard iron, gauss.
// S: soft iron, symmetric: [[s_xx, s_xy, s_xz], [s_xy, s_yy, s_yz], [s_xz, s_yz, s_zz]]. A
// rotation part of S would be the same thing as D and is left to D (gauge). The vertical
// parts are a block of their own so that a caller can hold them or put priors on them (a car
// tilts a few degrees only; they are barely observable from driving).
// Scale gauge: S and B_h trade off; B_h is a constant (the smoother uses B_h = 1: S carries the
// field strength in 1/gauss and h is dimensionless).
// W: square-root information of the 2x2 covariance of h (dimensionless with B_h = 1, i.e. about
// the heading error in rad), W^T W = Sigma^-1.
// Blocks: heading [1], hard_iron [3], soft_iron_h [3] = (s_xx, s_xy, s_yy),
// soft_iron_v [3] = (s_xz, s_yz, s_zz), heading_offset [1]. Residual: 2.
#pragma once

#include <ceres/autodiff_cost_function.h>

#include <Eigen/Core>
#include <cmath>

#include "factors/whitening.h"

namespace navfuse {

struct MagnetometerSample {
  Eigen::Vector3d mag_gauss = Eigen::Vector3d::Zero();
  double roll_rad = 0;
  double pitch_rad = 0;
};

class MagnetometerFactor {
 public:
  static constexpr int kResidualSize = 2;
  static constexpr int kHeadingSize = 1;
  static constexpr int kHardIronSize = 3;
  static constexpr int kSoftIronHSize = 3;
  static constexpr int kSoftIronVSize = 3;
  static constexpr int kHeadingOffsetSize = 1;

  MagnetometerFactor(const MagnetometerSample& sample, double horizontal_field,
                     const Eigen::Matrix2d& covariance)
      : sample_(sample),
        horizontal_field_(horizontal_field),
        sqrt_information_(SqrtInformation<2>(covariance)) {}

  // The tilt-compensated horizontal field h (before comparing with the heading).
  template <typename T>
  static Eigen::Matrix<T, 2, 1> Horizontal(const MagnetometerSample& s, const T* hard_iron,
                                           const T* soft_iron_h, const T* soft_iron_v) {
    using std::cos;
    using std::sin;
    const T dx = T(s.mag_gauss.x()) - hard_iron[0];
    const T dy = T(s.mag_gauss.y()) - hard_iron[1];
    const T dz = T(s.mag_gauss.z()) - hard_iron[2];
    const T cx = soft_iron_h[0] * dx + soft_iron_h[1] * dy + soft_iron_v[0] * dz;
    const T cy = soft_iron_h[1] * dx + soft_iron_h[2] * dy + soft_iron_v[1] * dz;
    const T cz = soft_iron_v[0] * dx + soft_iron_v[1] * dy + soft_iron_v[2] * dz;
    const double cp = cos(s.roll_rad), sp = sin(s.roll_rad);
    const double ct = cos(s.pitch_rad), st = sin(s.pitch_rad);
    Eigen::Matrix<T, 2, 1> h;
    h[0] = cx * ct + cy * (st * sp) + cz * (st * cp);
    h[1] = cy * cp - cz * sp;
    return h;
  }

  template <typename T>
  bool operator()(const T* heading, const T* hard_iron, const T* soft_iron_h, const T* soft_iron_v,
                  const T* heading_offset, T* residual) const {
    using std::cos;
    using std::sin;
    const Eigen::Matrix<T, 2, 1> h = Horizontal(sample_, hard_iron, soft_iron_h, soft_iron_v);
    const T magnetic_heading = heading[0] - heading_offset[0];
    Eigen::Matrix<T, 2, 1> e;
    e[0] = h[0] - T(horizontal_field_) * cos(magnetic_heading);
    e[1] = h[1] + T(horizontal_field_) * sin(magnetic_heading);
    Eigen::Map<Eigen::Matrix<T, 2, 1>> r(residual);
    r = sqrt_information_.cast<T>() * e;
    return true;
  }

  static ceres::CostFunction* Create(const MagnetometerSample& sample, double horizontal_field,
                                     const Eigen::Matrix2d& covariance) {
    return new ceres::AutoDiffCostFunction<MagnetometerFactor, kResidualSize, kHeadingSize,
                                           kHardIronSize, kSoftIronHSize, kSoftIronVSize,
                                           kHeadingOffsetSize>(
        new MagnetometerFactor(sample, horizontal_field, covariance));
  }

 private:
  MagnetometerSample sample_;
  double horizontal_field_;
  Eigen::Matrix2d sqrt_information_;
};

}  // namespace navfuse
