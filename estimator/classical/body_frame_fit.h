// The circles calibration's body-frame refinement (mag_calibration.cc): S = blockdiag(S2, 1) in
// the BODY frame (soft iron belongs to the car, not to the level frame), per-sample tilt.
// Parameters p: b (3), S2 = [[p3, p4], [p4, (1 + p4^2) / p3]] (symmetric, det 1), B_h.
// Residuals per sample: |h_xy| - B_h and h_z - B_h tan(I), with h = R(roll_k, pitch_k) S (m_k - b).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace navfuse {

using BodyParams = Eigen::Matrix<double, 6, 1>;

struct BodyFit {
  BodyParams p;
  double rms = 0;  // of the residuals at p, gauss
};

// The 3x3 soft iron of p.
Eigen::Matrix3d SoftFromParams(const BodyParams& p);

// The residuals of the samples idx (2 each) and, when j is not null, their Jacobian in p
// (analytic: d = m - b, h = R S d, dh/db = -R S, dh/dp3 = R (d_x, -(1 + p4^2) / p3^2 d_y, 0),
// dh/dp4 = R (d_y, d_x + 2 p4 / p3 d_y, 0)).
void BodyResiduals(const BodyParams& p, const std::vector<Eigen::Vector3d>& m,
                   const std::vector<Eigen::Matrix3d>& rot, double tan_inc,
                   const std::vector<size_t>& idx, Eigen::VectorXd* r, Eigen::MatrixXd* j);

// Gauss-Newton with a little damping from start, at most iterations steps, over the samples idx,
// each counted weight[q] times (null: once; a bootstrap replicate's repeated draws).
BodyFit RefineBodyFrame(const BodyParams& start, const std::vector<Eigen::Vector3d>& m,
                        const std::vector<Eigen::Matrix3d>& rot, double tan_inc,
                        const std::vector<size_t>& idx, int iterations,
                        const std::vector<double>* weight = nullptr);

}  // namespace navfuse
