// Whitening shared by the factors: from a covariance Sigma, the square-root information S with
// S^T S = Sigma^-1, so that |S e|^2 = e^T Sigma^-1 e. (The upper Cholesky factor of the
// information, not the lower one: left-multiplying by L of Sigma^-1 = L L^T gives e^T L^T L e,
// which is wrong for a non-diagonal Sigma.)
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace navfuse {

template <int N>
Eigen::Matrix<double, N, N> SqrtInformation(const Eigen::Matrix<double, N, N>& covariance) {
  const Eigen::Matrix<double, N, N> information = covariance.inverse();
  // information = L L^T = U^T U with U = L^T; residual = U e.
  return information.llt().matrixU();
}

template <int N>
Eigen::Matrix<double, N, N> SqrtInformationFromSigma(double sigma) {
  return Eigen::Matrix<double, N, N>::Identity() / sigma;
}

}  // namespace navfuse
