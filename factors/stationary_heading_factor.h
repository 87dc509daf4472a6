// StationaryHeadingFactor: while the car stands still its heading does not change, whatever
// the gyro says; with GyroIntegrationFactor over the same interval this measures the gyro bias.
//
//   r = (psi_{k+1} - psi_k) / sigma
//
// psi: heading, rad; sigma: rad over the knot interval (tight).
// Blocks: heading_k [1], heading_k1 [1]. Residual: 1.
#pragma once

#include <ceres/autodiff_cost_function.h>

namespace navfuse {

class StationaryHeadingFactor {
 public:
  static constexpr int kResidualSize = 1;
  static constexpr int kHeadingSize = 1;

  explicit StationaryHeadingFactor(double sigma_rad) : inv_sigma_(1.0 / sigma_rad) {}

  template <typename T>
  bool operator()(const T* heading_k, const T* heading_k1, T* residual) const {
    residual[0] = (heading_k1[0] - heading_k[0]) * inv_sigma_;
    return true;
  }

  static ceres::CostFunction* Create(double sigma_rad) {
    return new ceres::AutoDiffCostFunction<StationaryHeadingFactor, kResidualSize, kHeadingSize,
                                           kHeadingSize>(new StationaryHeadingFactor(sigma_rad));
  }

 private:
  double inv_sigma_;
};

}  // namespace navfuse
