#include "estimator/classical/body_frame_fit.h"

#include <Eigen/Dense>
#include <cmath>

namespace navfuse {

Eigen::Matrix3d SoftFromParams(const BodyParams& p) {
  Eigen::Matrix3d s = Eigen::Matrix3d::Identity();
  s(0, 0) = p(3);
  s(0, 1) = s(1, 0) = p(4);
  s(1, 1) = (1 + p(4) * p(4)) / p(3);
  return s;
}

namespace {

// Sample k's two residuals and, when jac is not null, their rows of the Jacobian.
void SampleResidual(const BodyParams& p, const Eigen::Matrix3d& s, const Eigen::Vector3d& m,
                    const Eigen::Matrix3d& rk, double tan_inc, Eigen::Vector2d* r,
                    Eigen::Matrix<double, 2, 6>* jac) {
  const Eigen::Vector3d d = m - p.head<3>();
  const Eigen::Vector3d h = rk * (s * d);
  const double hn = h.head<2>().norm();
  *r = Eigen::Vector2d(hn - p(5), h.z() - p(5) * tan_inc);
  if (!jac) return;
  Eigen::Matrix<double, 3, 6> dh;
  dh.leftCols<3>() = -rk * s;
  dh.col(3) = rk * Eigen::Vector3d(d.x(), -(1 + p(4) * p(4)) / (p(3) * p(3)) * d.y(), 0.0);
  dh.col(4) = rk * Eigen::Vector3d(d.y(), d.x() + 2 * p(4) / p(3) * d.y(), 0.0);
  dh.col(5).setZero();
  jac->row(0) = (h.x() * dh.row(0) + h.y() * dh.row(1)) / hn;
  (*jac)(0, 5) = -1.0;
  jac->row(1) = dh.row(2);
  (*jac)(1, 5) = -tan_inc;
}

}  // namespace

void BodyResiduals(const BodyParams& p, const std::vector<Eigen::Vector3d>& m,
                   const std::vector<Eigen::Matrix3d>& rot, double tan_inc,
                   const std::vector<size_t>& idx, Eigen::VectorXd* r, Eigen::MatrixXd* j) {
  const Eigen::Matrix3d s = SoftFromParams(p);
  r->resize(2 * idx.size());
  if (j) j->resize(2 * idx.size(), 6);
  Eigen::Vector2d ri;
  Eigen::Matrix<double, 2, 6> ji;
  for (size_t i = 0; i < idx.size(); ++i) {
    SampleResidual(p, s, m[idx[i]], rot[idx[i]], tan_inc, &ri, j ? &ji : nullptr);
    r->segment<2>(2 * i) = ri;
    if (j) j->middleRows<2>(2 * i) = ji;
  }
}

BodyFit RefineBodyFrame(const BodyParams& start, const std::vector<Eigen::Vector3d>& m,
                        const std::vector<Eigen::Matrix3d>& rot, double tan_inc,
                        const std::vector<size_t>& idx, int iterations,
                        const std::vector<double>* weight) {
  BodyFit fit;
  fit.p = start;
  Eigen::Vector2d ri;
  Eigen::Matrix<double, 2, 6> ji;
  auto w = [&](size_t q) { return weight ? (*weight)[q] : 1.0; };
  for (int it = 0; it < iterations; ++it) {
    // The normal equations summed sample by sample (J is never stored).
    const Eigen::Matrix3d s = SoftFromParams(fit.p);
    Eigen::Matrix<double, 6, 6> jtj = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> jtr = Eigen::Matrix<double, 6, 1>::Zero();
    for (size_t q = 0; q < idx.size(); ++q) {
      SampleResidual(fit.p, s, m[idx[q]], rot[idx[q]], tan_inc, &ri, &ji);
      const Eigen::Matrix<double, 2, 6> wji = w(q) * ji;
      jtj.noalias() += wji.transpose() * ji;
      jtr.noalias() += wji.transpose() * ri;
    }
    jtj.diagonal() *= 1.0 + 1e-6;
    BodyParams step = -jtj.ldlt().solve(jtr);
    if (!step.allFinite()) break;
    fit.p += step;
    if (step.norm() < 1e-10) break;
  }
  const Eigen::Matrix3d s = SoftFromParams(fit.p);
  double sum2 = 0, sum_w = 0;
  for (size_t q = 0; q < idx.size(); ++q) {
    SampleResidual(fit.p, s, m[idx[q]], rot[idx[q]], tan_inc, &ri, nullptr);
    sum2 += w(q) * ri.squaredNorm();
    sum_w += w(q);
  }
  fit.rms = std::sqrt(sum2 / (2.0 * sum_w));
  return fit;
}

}  // namespace navfuse
