// What each job needs from the recording (estimator/jobs/input_check.cc).
#include <gtest/gtest.h>

#include "estimator/jobs/job_steps.h"

namespace navfuse {
namespace {

Drive WithSamples(size_t imu, size_t gps) {
  Drive d;
  for (size_t i = 0; i < imu; ++i) {
    ImuSample s;
    s.t_s = 1711303200.0 + 0.025 * i;
    d.imu.push_back(s);
  }
  for (size_t i = 0; i < gps; ++i) {
    GpsFix f;
    f.t_s = 1711303200.0 + i;
    f.lat_deg = 42.3371;
    f.lon_deg = -71.0895;
    d.gps.push_back(f);
  }
  return d;
}

TEST(CheckJobInputs, ImuOnlyIsRefusedByTheGpsJobsAndPointsToCalibrate) {
  const Drive d = WithSamples(400, 0);
  for (const char* command : {"filter", "smooth", "compare"}) {
    const Status st = CheckJobInputs(d, command);
    ASSERT_FALSE(st.ok()) << command;
    EXPECT_EQ(st.message(),
              std::string("no GPS fixes (400 IMU samples); ") + command +
                  " needs both IMU and GPS: give the GPS recording too (calibrate works on the "
                  "IMU alone)");
  }
  EXPECT_TRUE(CheckJobInputs(d, "calibrate").ok());
}

TEST(CheckJobInputs, GpsOnlyIsRefusedByEveryJob) {
  const Drive d = WithSamples(0, 12);
  for (const char* command : {"filter", "smooth", "compare"})
    EXPECT_EQ(CheckJobInputs(d, command).message(),
              std::string("no IMU data (12 GPS fixes); ") + command +
                  " needs both IMU and GPS: give the IMU recording too");
  EXPECT_NE(CheckJobInputs(d, "calibrate").message().find("no IMU data (12 GPS fixes)"),
            std::string::npos);
}

TEST(CheckJobInputs, SentencesWithoutAFixAreCountedAsSuch) {
  Drive d = WithSamples(400, 0);
  d.no_fix_count = 35;
  EXPECT_NE(CheckJobInputs(d, "filter")
                .message()
                .find("no GPS fixes (35 GPS sentences without a "
                      "fix, 400 IMU samples)"),
            std::string::npos);
  EXPECT_TRUE(CheckJobInputs(WithSamples(400, 3), "compare").ok());
}

}  // namespace
}  // namespace navfuse
