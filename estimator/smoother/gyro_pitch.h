// The pitch gravity is taken out of accel x with (model.gyro_pitch_tau_s): the gyro's Euler pitch
// rate integrated, held over tau to the IMU's own pitch, and that pitch first cleared of its
// response to the car's acceleration (model.pitch_response_time_s).
#pragma once

#include <string>
#include <vector>

#include "estimator/smoother/knot_increments.h"
#include "estimator/smoother/smoother.h"

namespace navfuse {
namespace smoother {

// theta = theta_g + LP(theta_ref - theta_g) into each point's pitch and g_sin_pitch (imu_pitch
// kept), theta_g the Euler pitch rate integrated, LP a first-order low pass over tau_s run
// forwards and then backwards (zero phase, so a constant gyro bias, a ramp in theta_g, passes
// through unchanged), theta_ref the IMU's pitch less PitchResponse. Across a gap longer than
// max_gap_s theta_g is held; the IMU's pitch then carries the change, over tau. The note says what
// response was taken out (empty: none asked for).
void GyroAidedPitch(const SmootherModelOptions& m, double max_gap_s, std::vector<ImuPoint>* imu,
                    std::string* note);

}  // namespace smoother
}  // namespace navfuse
