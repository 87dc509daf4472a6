// PriorFactor<N>: a Gaussian prior on one N-vector parameter block (calibration from a circles
// run, declination, x_c, the vertical hard iron). Priors are explicit factors, never hidden in
// the initial values, so the report can say what information came from where.
//
//   r = S (x - x0),   S^T S = Sigma^-1
//
// Units are those of the parameter. Blocks: x [N]. Residual: N.
#pragma once

#include <ceres/autodiff_cost_function.h>

#include <Eigen/Core>

#include "factors/whitening.h"

namespace navfuse {

template <int N>
class PriorFactor {
 public:
  static constexpr int kResidualSize = N;
  static constexpr int kParameterSize = N;

  PriorFactor(const Eigen::Matrix<double, N, 1>& x0, const Eigen::Matrix<double, N, N>& covariance)
      : x0_(x0), sqrt_information_(SqrtInformation<N>(covariance)) {}

  template <typename T>
  bool operator()(const T* x, T* residual) const {
    Eigen::Map<const Eigen::Matrix<T, N, 1>> xv(x);
    Eigen::Map<Eigen::Matrix<T, N, 1>> r(residual);
    r = sqrt_information_.template cast<T>() * (xv - x0_.template cast<T>());
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Matrix<double, N, 1>& x0,
                                     const Eigen::Matrix<double, N, N>& covariance) {
    return new ceres::AutoDiffCostFunction<PriorFactor<N>, kResidualSize, kParameterSize>(
        new PriorFactor<N>(x0, covariance));
  }
  // Scalar convenience: x ~ N(x0, sigma^2).
  static ceres::CostFunction* Create(double x0, double sigma) {
    static_assert(N == 1, "scalar prior");
    return Create(Eigen::Matrix<double, 1, 1>(x0), Eigen::Matrix<double, 1, 1>(sigma * sigma));
  }

 private:
  Eigen::Matrix<double, N, 1> x0_;
  Eigen::Matrix<double, N, N> sqrt_information_;
};

}  // namespace navfuse
