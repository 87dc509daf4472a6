#include "estimator/classical/body_frame_fit.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

namespace navfuse {
namespace {

// Samples of a field of horizontal strength bh and dip tan_inc seen through soft iron s and hard
// iron b, at tilts of a few degrees and every heading.
struct Samples {
  std::vector<Eigen::Vector3d> m;
  std::vector<Eigen::Matrix3d> rot;
  std::vector<size_t> idx;
};

Samples MakeSamples(const BodyParams& truth, double tan_inc, double noise, int n) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  Samples s;
  const Eigen::Matrix3d soft = SoftFromParams(truth);
  for (int i = 0; i < n; ++i) {
    const double yaw = 2 * M_PI * i / n, roll = 0.05 * std::sin(0.3 * i),
                 pitch = 0.04 * std::cos(0.2 * i);
    const Eigen::Matrix3d r = (Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    // h = R S (m - b) with h the level field turned by yaw.
    const Eigen::Vector3d h(truth(5) * std::cos(yaw), truth(5) * std::sin(yaw), truth(5) * tan_inc);
    Eigen::Vector3d m = soft.inverse() * (r.transpose() * h) + truth.head<3>();
    for (int a = 0; a < 3; ++a) m(a) += noise * normal(rng);
    s.m.push_back(m);
    s.rot.push_back(r);
    s.idx.push_back(i);
  }
  return s;
}

TEST(BodyFrameFit, JacobianMatchesCentralDifferences) {
  BodyParams p;
  p << 0.12, -0.05, 0.3, 1.08, 0.04, 0.21;
  const Samples s = MakeSamples(p, 2.2, 0.002, 50);
  BodyParams at = p;
  at << 0.1, -0.04, 0.28, 1.05, 0.03, 0.2;  // away from the optimum: non-zero residuals
  Eigen::VectorXd r, rp, rm;
  Eigen::MatrixXd j;
  BodyResiduals(at, s.m, s.rot, 2.2, s.idx, &r, &j);
  for (int c = 0; c < 6; ++c) {
    BodyParams q = at;
    const double h = 1e-6;
    q(c) += h;
    BodyResiduals(q, s.m, s.rot, 2.2, s.idx, &rp, nullptr);
    q(c) -= 2 * h;
    BodyResiduals(q, s.m, s.rot, 2.2, s.idx, &rm, nullptr);
    const Eigen::VectorXd numeric = (rp - rm) / (2 * h);
    EXPECT_LT((j.col(c) - numeric).cwiseAbs().maxCoeff(), 1e-7) << "column " << c;
  }
}

TEST(BodyFrameFit, RefinementFindsTheTruthFromANearbyStart) {
  BodyParams truth;
  truth << 0.12, -0.05, 0.3, 1.08, 0.04, 0.21;
  const Samples s = MakeSamples(truth, 2.2, 0.0, 200);
  BodyParams start = truth;
  start(0) += 0.02;
  start(1) -= 0.02;
  start(3) = 1.0;
  start(4) = 0.0;
  const BodyFit fit = RefineBodyFrame(start, s.m, s.rot, 2.2, s.idx, 15);
  EXPECT_LT((fit.p - truth).cwiseAbs().maxCoeff(), 1e-6) << fit.p.transpose();
  EXPECT_LT(fit.rms, 1e-9);
}

}  // namespace
}  // namespace navfuse
