#include "estimator/smoother/marginals.h"

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <array>
#include <cmath>

#include "drivers/format.h"
#include "estimator/smoother/solution.h"

namespace navfuse {
namespace smoother {
namespace {

// Diagonal of H^-1 for every parameter of the problem (selected inversion of H = J^T J by the
// Takahashi recursion on its sparse LDL^T factor), in the order of `blocks`.
bool MarginalVariances(ceres::Problem& problem, const std::vector<double*>& blocks,
                       std::vector<double>* variance) {
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  eo.apply_loss_function = true;
  eo.num_threads = 2;
  ceres::CRSMatrix crs;
  double cost = 0;
  if (!problem.Evaluate(eo, &cost, nullptr, nullptr, &crs)) return false;
  const int n = crs.num_cols;
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(crs.values.size());
  for (int r = 0; r < crs.num_rows; ++r)
    for (int i = crs.rows[r]; i < crs.rows[r + 1]; ++i)
      trip.emplace_back(r, crs.cols[i], crs.values[i]);
  Eigen::SparseMatrix<double> j(crs.num_rows, n);
  j.setFromTriplets(trip.begin(), trip.end());
  const Eigen::SparseMatrix<double> h = Eigen::SparseMatrix<double>(j.transpose() * j);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt;
  ldlt.compute(h);
  if (ldlt.info() != Eigen::Success) return false;
  const Eigen::SparseMatrix<double>& l = ldlt.matrixL();  // unit lower, column-major
  const Eigen::VectorXd d = ldlt.vectorD();
  // Z = (P H P^T)^-1 on the pattern of L: for j from n-1 down,
  //   Z_ij = -sum_{k>j, L_kj != 0} L_kj Z_ki  (i > j in the pattern of column j)
  //   Z_jj = 1/d_j - sum_{k>j} L_kj Z_kj.
  const int* outer = l.outerIndexPtr();
  const int* inner = l.innerIndexPtr();
  const double* val = l.valuePtr();
  std::vector<double> z(l.nonZeros(), 0.0), zdiag(n, 0.0);
  auto find = [&](int row, int col) -> double {  // Z(row, col), row >= col
    if (row == col) return zdiag[col];
    const int* b = inner + outer[col];
    const int* e = inner + outer[col + 1];
    const int* it = std::lower_bound(b, e, row);
    if (it == e || *it != row) return 0.0;  // outside the pattern: not needed for the diagonal
    return z[it - inner];
  };
  for (int c = n - 1; c >= 0; --c) {
    const int b = outer[c], e = outer[c + 1];
    int start = b;
    while (start < e && inner[start] <= c) ++start;  // skip a stored unit diagonal if any
    for (int a = e - 1; a >= start; --a) {
      const int i = inner[a];
      double sum = 0;
      for (int q = start; q < e; ++q) {
        const int k = inner[q];
        sum += val[q] * (k >= i ? find(k, i) : find(i, k));
      }
      z[a] = -sum;
    }
    double sum = 0;
    for (int q = start; q < e; ++q) sum += val[q] * z[q];
    zdiag[c] = 1.0 / d[c] - sum;
  }
  // Undo the permutation: H^-1 = P^T Z P.
  const auto& perm = ldlt.permutationP();
  variance->assign(n, kNaN);
  for (int i = 0; i < n; ++i) (*variance)[i] = zdiag[perm.indices()[i]];
  return true;
}

}  // namespace

void ComputeCovariance(const Prepared& p, const SmootherOptions& o, const Built& built,
                       const SmootherProgressCallback& progress, Clock::time_point t_start,
                       State* sp, SmootherResult* result) {
  State& s = *sp;
  Calibration& sg = result->sigma;
  const double kscale =
      std::sqrt(std::max(1e-12, s.soft_h[0] * s.soft_h[2] - s.soft_h[1] * s.soft_h[1]));
  const bool ba_levelled = o.model.use_imu_attitude && p.tilt.applied;
  if (o.marginals.compute_covariance) {
    if (progress)
      progress({"covariance", result->iterations, result->final_cost, Seconds(t_start)});
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::SPARSE_QR;
    co.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
    co.num_threads = o.solver.num_threads;
    co.apply_loss_function = true;
    ceres::Covariance cov(co);
    std::vector<std::pair<const double*, const double*>> pairs;
    for (const GlobalBlock& g : GlobalBlocks(&s, o))
      if (g.estimated) pairs.emplace_back(g.values, g.values);
    // The soft iron's normalisation reads the whole 6x6 of (soft_h, soft_v), held or not.
    pairs.emplace_back(s.soft_v.data(), s.soft_v.data());
    pairs.emplace_back(s.soft_h.data(), s.soft_v.data());
    // A few bias knots: the mean's sigma is at most about theirs (neighbours correlate).
    std::vector<int> sample_j;
    for (int q = 1; q <= 5; ++q) sample_j.push_back(std::min(p.num_bias - 1, q * p.num_bias / 6));
    for (int j : sample_j) {
      pairs.emplace_back(&s.gyro_bias[j], &s.gyro_bias[j]);
      pairs.emplace_back(&s.accel_bias[j], &s.accel_bias[j]);
    }
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    if (cov.Compute(pairs, built.problem.get())) {
      auto var1 = [&](const double* b) {
        double v = kNaN;
        cov.GetCovarianceBlock(b, b, &v);
        return v;
      };
      Eigen::Matrix3d hb;
      cov.GetCovarianceBlock(s.hard_iron.data(), s.hard_iron.data(), hb.data());
      for (int i = 0; i < 3; ++i) sg.hard_iron_gauss[i] = Sqrt0(hb(i, i));
      // Soft iron: propagate the 6x6 covariance of (soft_h, soft_v) through the normalisation.
      Eigen::Matrix<double, 6, 6> c6 = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix3d hh, vv, hv;
      cov.GetCovarianceBlock(s.soft_h.data(), s.soft_h.data(), hh.data());
      cov.GetCovarianceBlock(s.soft_v.data(), s.soft_v.data(), vv.data());
      cov.GetCovarianceBlock(s.soft_h.data(), s.soft_v.data(), hv.data());
      // Ceres returns row-major blocks; the maps above are column-major: transpose.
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
      sg.gps_time_offset_s = o.model.estimate_time_offset ? Sqrt0(var1(&s.time_offset)) : 0.0;
      sg.gps_antenna_x_m = o.model.estimate_antenna_arm ? Sqrt0(var1(&s.antenna_x)) : 0.0;
      double vg = 0, va = 0;
      for (int j : sample_j) {
        vg += var1(&s.gyro_bias[j]);
        va += var1(&s.accel_bias[j]);
      }
      sg.gyro_bias_rad_s = Sqrt0(vg / sample_j.size());
      // The level b_a is relative to: the gyro's, to the correction's sigma, else the IMU's
      // own pitch, with its unknown bias (times g).
      const double pitch_term = !o.model.use_imu_attitude ? 0.0
                                : ba_levelled             ? kGravity * p.tilt.sigma_pitch_rad
                                              : kGravity * o.priors.attitude_bias_sigma_deg * kDeg;
      sg.accel_bias_m_s2 = Sqrt0(va / sample_j.size() + pitch_term * pitch_term);
      result->sigma_method =
          "ceres::Covariance (SPARSE_QR) of the global blocks at the solution, robust weights "
          "applied; formal, from the white-noise model";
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
    } else {
      result->notes.push_back("covariance: the problem is rank deficient at the solution");
    }
  }
}

void ComputeTrajectorySigma(const Prepared& p, const SmootherOptions& o, const Built& built,
                            State* sp, SmootherResult* result) {
  State& s = *sp;
  const int K = p.num_knots;
  if (o.marginals.compute_trajectory_sigma) {
    std::vector<double*> blocks;
    for (int k = 0; k < K; ++k) {
      blocks.push_back(s.position[k].data());
      blocks.push_back(&s.heading[k]);
      blocks.push_back(&s.speed[k]);
    }
    const size_t traj_params = blocks.size() / 3 * 4;
    for (int j = 0; j < p.num_bias; ++j) {
      blocks.push_back(&s.gyro_bias[j]);
      blocks.push_back(&s.accel_bias[j]);
    }
    for (auto& w : s.wander) blocks.push_back(w.data());
    for (const GlobalBlock& g : GlobalBlocks(&s, o))
      if (g.estimated) blocks.push_back(g.values);
    std::vector<double> var;
    // The hard iron block with a subset manifold has a constant column: skip the inversion then.
    if (o.model.estimate_vertical_iron && MarginalVariances(*built.problem, blocks, &var) &&
        var.size() >= traj_params) {
      for (int k = 0; k < K; ++k) {
        SmootherKnot& n = result->knots[k];
        n.sigma_east_m = Sqrt0(var[4 * k]);
        n.sigma_north_m = Sqrt0(var[4 * k + 1]);
        n.sigma_heading_rad = Sqrt0(var[4 * k + 2]);
        n.sigma_speed_m_s = Sqrt0(var[4 * k + 3]);
      }
    }
  }
}

}  // namespace smoother
}  // namespace navfuse
