#include "estimator/common/local_frame.h"

#include <gtest/gtest.h>

namespace navfuse {
namespace {

TEST(LocalFrame, RoundTripAndAxes) {
  LocalFrame f(42.3371, -71.0895, 10.0);
  Eigen::Vector3d origin = f.ToEnu(42.3371, -71.0895, 10.0);
  EXPECT_NEAR(origin.norm(), 0.0, 1e-6);
  // 0.001 deg north is ~111 m north, nothing east.
  Eigen::Vector3d n = f.ToEnu(42.3381, -71.0895, 10.0);
  EXPECT_NEAR(n.y(), 111.0, 0.5);
  EXPECT_NEAR(n.x(), 0.0, 1e-3);
  Eigen::Vector3d e = f.ToEnu(42.3371, -71.0885, 10.0);
  EXPECT_GT(e.x(), 80.0);
  Eigen::Vector3d back = f.ToGeodetic(Eigen::Vector3d(123.0, -45.0, 0.0));
  Eigen::Vector3d again = f.ToEnu(back.x(), back.y(), back.z());
  EXPECT_NEAR(again.x(), 123.0, 1e-6);
  EXPECT_NEAR(again.y(), -45.0, 1e-6);
}

}  // namespace
}  // namespace navfuse
