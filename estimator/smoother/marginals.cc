#include "estimator/smoother/marginals.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>

#include "drivers/format.h"
#include "estimator/smoother/solution.h"
#include "estimator/smoother/stops.h"

namespace navfuse {
namespace smoother {
bool Marginals::Compute(const SmootherOptions& o, const Built& built, SparseCholesky* solver) {
  ok_ = false;
  columns_.clear();
  problem_ = built.problem.get();
  LmLinearization fresh;
  const LmLinearization* at = &built.at_solution;
  if (!at->equations) {
    fresh.equations = std::make_unique<const NormalEquations>(*built.problem);
    double cost = 0;
    std::vector<double> gradient;
    if (!fresh.equations->Linearize(&cost, &gradient, &fresh.jtj)) return false;
    at = &fresh;
  }
  const NormalEquations& ne = *at->equations;
  for (const NormalEquations::Columns& b : ne.BlockColumns())
    columns_[b.values] = {b.column, b.tangent};
  const int n = ne.num_columns();
  const Eigen::Map<const Eigen::SparseMatrix<double>> upper(n, n, static_cast<int>(at->jtj.size()),
                                                            ne.column_start().data(),
                                                            ne.row_index().data(), at->jtj.data());
  const std::vector<int> order =
      solver ? solver->Order(ne.column_start(), ne.row_index()) : std::vector<int>{};
  if (solver) solver->Release();
  if (!order.empty()) {
    ok_ = inverse_.Compute(upper, order, o.marginals.min_pivot_ratio);
  } else {
    const Eigen::SparseMatrix<double> lower = upper.transpose();
    ok_ = inverse_.Compute(lower, o.marginals.min_pivot_ratio);
  }
  return ok_;
}

double Marginals::Variance(const double* block, int i) const {
  const auto it = columns_.find(block);
  if (!ok_ || it == columns_.end() || i >= it->second.second) return kNaN;
  return inverse_.Diagonal(it->second.first + i);
}

bool Marginals::Block(const double* a, const double* b, double* out) const {
  const int na = problem_ ? problem_->ParameterBlockSize(a) : 0;
  const int nb = problem_ ? problem_->ParameterBlockSize(b) : 0;
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> m(out, na, nb);
  m.setZero();
  const auto ia = columns_.find(a), ib = columns_.find(b);
  if (!ok_) return false;
  if (ia == columns_.end() || ib == columns_.end()) return true;  // held: no variance
  const int ta = ia->second.second, tb = ib->second.second;
  Eigen::MatrixXd ct(ta, tb);
  for (int r = 0; r < ta; ++r)
    for (int c = 0; c < tb; ++c)
      if (!inverse_.Entry(ia->second.first + r, ib->second.first + c, &ct(r, c))) return false;
  m = Lift(a, na, ta) * ct * Lift(b, nb, tb).transpose();
  return true;
}

double Marginals::MeanVariance(const std::vector<const double*>& blocks) const {
  if (!ok_ || blocks.empty()) return kNaN;
  std::vector<std::pair<int, double>> a;
  a.reserve(blocks.size());
  for (const double* b : blocks) {
    const auto it = columns_.find(b);
    if (it == columns_.end()) return kNaN;
    a.emplace_back(it->second.first, 1.0 / blocks.size());
  }
  return inverse_.Quadratic(a);
}

Eigen::MatrixXd Marginals::Lift(const double* block, int ambient, int tangent) const {
  const ceres::Manifold* manifold = problem_->GetManifold(block);
  if (!manifold) return Eigen::MatrixXd::Identity(ambient, tangent);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> j(ambient, tangent);
  manifold->PlusJacobian(block, j.data());
  return j;
}

void ComputeCovariance(const Prepared& p, const SmootherOptions& o, const Marginals& cov, State* sp,
                       SmootherResult* result) {
  State& s = *sp;
  Calibration& sg = result->sigma;
  const double kscale = SoftIronScale(s);
  const bool ba_levelled = o.model.use_imu_attitude && p.tilt.applied;
  if (o.marginals.compute_covariance) {
    if (cov.ok()) {
      auto var1 = [&](const double* b) { return cov.Variance(b); };
      Eigen::Matrix3d hb;
      cov.Block(s.hard_iron.data(), s.hard_iron.data(), hb.data());
      for (int i = 0; i < 3; ++i) sg.hard_iron_gauss[i] = Sqrt0(hb(i, i));
      // Soft iron: propagate the 6x6 covariance of (soft_h, soft_v) through the normalisation.
      Eigen::Matrix<double, 6, 6> c6 = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix3d hh, vv, hv;
      cov.Block(s.soft_h.data(), s.soft_h.data(), hh.data());
      cov.Block(s.soft_v.data(), s.soft_v.data(), vv.data());
      cov.Block(s.soft_h.data(), s.soft_v.data(), hv.data());
      // Block writes row-major; the maps above are column-major: transpose.
      hh.transposeInPlace();
      vv.transposeInPlace();
      hv.transposeInPlace();
      c6.block<3, 3>(0, 0) = hh;
      c6.block<3, 3>(3, 3) = vv;
      c6.block<3, 3>(0, 3) = hv;
      c6.block<3, 3>(3, 0) = hv.transpose();
      Eigen::Matrix<double, 9, 6> jac;
      const Eigen::Matrix3d s0 = NormalisedSoftIron(s.soft_h, s.soft_v);
      for (int q = 0; q < 6; ++q) {
        std::array<double, 3> h = s.soft_h, v = s.soft_v;
        const double step = 1e-6 * std::max(1.0, kscale);
        (q < 3 ? h[q] : v[q - 3]) += step;
        const Eigen::Matrix3d d = (NormalisedSoftIron(h, v) - s0) / step;
        for (int r = 0; r < 3; ++r)
          for (int cc = 0; cc < 3; ++cc) jac(r * 3 + cc, q) = d(r, cc);
      }
      const Eigen::Matrix<double, 9, 9> c9 = jac * c6 * jac.transpose();
      for (int r = 0; r < 3; ++r)
        for (int cc = 0; cc < 3; ++cc) sg.soft_iron(r, cc) = Sqrt0(c9(r * 3 + cc, r * 3 + cc));
      sg.heading_offset_deg = Sqrt0(var1(&s.heading_offset)) / kDeg;
      sg.velocity_scale = Sqrt0(var1(&s.velocity_scale));
      sg.x_c_m = Sqrt0(var1(&s.x_c));
      result->lateral_bias_sigma_m_s2 = Sqrt0(var1(&s.lateral_bias));
      result->accel_x_arm_sigma_m = Sqrt0(var1(AccelXArm(s, o.model.accel_x_arm_is_x_c)));
      result->mount_yaw_sigma_deg =
          o.model.estimate_mount_yaw ? Sqrt0(var1(&s.mount_yaw)) / kDeg : 0.0;
      sg.gps_time_offset_s = o.model.estimate_time_offset ? Sqrt0(var1(&s.time_offset)) : 0.0;
      sg.gps_antenna_x_m = o.model.estimate_antenna_arm ? Sqrt0(var1(&s.antenna_x)) : 0.0;
      // The estimates are the bias knots' means (solution.cc), their sigma the mean's.
      std::vector<const double*> gb, ab;
      for (int j = 0; j < p.num_bias; ++j) {
        gb.push_back(&s.gyro_bias[j]);
        ab.push_back(&s.accel_bias[j]);
      }
      // The yaw integral's discretisation error follows the turns and goes into the bias.
      const double span = p.imu.size() > 1 ? p.imu.back().t - p.imu.front().t : 0.0;
      const double yaw_term =
          span > 0 ? YawIntegralError(p.imu, 2.0 * o.knots.max_sample_hold_s) / span : 0.0;
      sg.gyro_bias_rad_s = Sqrt0(cov.MeanVariance(gb) + yaw_term * yaw_term);
      // The level b_a is relative to: the gyro's, to the correction's sigma, else the IMU's
      // own pitch, with its unknown bias (times g).
      const double pitch_term = !o.model.use_imu_attitude ? 0.0
                                : ba_levelled             ? kGravity * p.tilt.sigma_pitch_rad
                                              : kGravity * o.priors.attitude_bias_sigma_deg * kDeg;
      // The stops pin b_a to the level there, which the AHRS's settling after braking moves, by
      // as much at each stop and independently once the levelling takes out the pitch's response
      // to the braking (EstimateTiltCorrection): b_a, the mean, carries it over the stops' count.
      int stops = 0;
      const double drift = PitchDriftAtStops(p, o.marginals.pitch_drift_min_stop_s, &stops);
      const double stop_term = o.model.use_imu_attitude && std::isfinite(drift)
                                   ? kGravity * drift / std::sqrt(static_cast<double>(stops))
                                   : 0.0;
      sg.accel_bias_m_s2 =
          Sqrt0(cov.MeanVariance(ab) + pitch_term * pitch_term + stop_term * stop_term);
      result->sigma_method =
          "selected inversion of J^T J's sparse LDL^T at the solution (every block, robust "
          "weights applied); formal, from the white-noise model";
      const double d_arm = result->accel_x_arm_m - s.x_c;
      if (!o.model.accel_x_arm_is_x_c &&
          std::abs(d_arm) >
              o.marginals.arm_note_sigmas * std::hypot(result->accel_x_arm_sigma_m, sg.x_c_m))
        result->notes.push_back(Printf(
            "accel x: its turn term (omega^2) has an arm of %.2f +- %.2f m against x_c %.2f +- "
            "%.2f m from the lateral factor: accel x sees turns through more than the rigid "
            "planar car (rear-axle slip and pitch in turns, perhaps); x_c is the lateral "
            "factor's",
            result->accel_x_arm_m, result->accel_x_arm_sigma_m, s.x_c, sg.x_c_m));
      const double yaw = result->mount_yaw_deg, yaw_sigma = result->mount_yaw_sigma_deg;
      if (o.model.estimate_mount_yaw &&
          std::abs(yaw) > o.marginals.mount_yaw_note_sigmas * yaw_sigma)
        result->notes.push_back(Printf(
            "mount: the IMU's x axis points %.1f +- %.1f deg %s of the car's forward (from the "
            "turns, whose lateral acceleration a yawed mount puts into accel x); speed, s_a and "
            "x_c are the car's",
            std::abs(yaw), yaw_sigma, yaw > 0 ? "left" : "right"));
    } else {
      result->notes.push_back("covariance: the problem is rank deficient at the solution");
    }
  }
}

void ComputeTrajectorySigma(const Prepared& p, const SmootherOptions& o, const Marginals& cov,
                            State* sp, SmootherResult* result) {
  State& s = *sp;
  if (!o.marginals.compute_trajectory_sigma || !cov.ok()) return;
  for (int k = 0; k < p.num_knots; ++k) {
    SmootherKnot& n = result->knots[k];
    n.sigma_east_m = Sqrt0(cov.Variance(s.position[k].data(), 0));
    n.sigma_north_m = Sqrt0(cov.Variance(s.position[k].data(), 1));
    n.sigma_heading_rad = Sqrt0(cov.Variance(&s.heading[k]));
    n.sigma_speed_m_s = Sqrt0(cov.Variance(&s.speed[k]));
  }
}

}  // namespace smoother
}  // namespace navfuse
