#include "estimator/smoother/gyro_pitch.h"

#include <algorithm>
#include <cmath>

#include "drivers/format.h"
#include "estimator/common/numeric.h"

namespace navfuse {
namespace smoother {
namespace {

double ImuPitch(const ImuPoint& q) {
  return std::asin(std::clamp(q.g_sin_pitch / kGravity, -1.0, 1.0));
}

// x low-passed over tau_s (first order), forwards and then backwards: zero phase.
std::vector<double> ZeroPhaseLowPass(const std::vector<ImuPoint>& v, const std::vector<double>& x,
                                     double tau_s) {
  const size_t n = x.size();
  std::vector<double> low(n);
  low[0] = x[0];
  for (size_t i = 1; i < n; ++i) {
    const double a = std::exp(-(v[i].t - v[i - 1].t) / tau_s);
    low[i] = a * low[i - 1] + (1.0 - a) * x[i];
  }
  for (size_t i = n - 1; i-- > 0;) {
    const double a = std::exp(-(v[i + 1].t - v[i].t) / tau_s);
    low[i] = a * low[i + 1] + (1.0 - a) * low[i];
  }
  return low;
}

std::vector<double> HighPass(const std::vector<ImuPoint>& v, std::vector<double> x, double tau_s) {
  const std::vector<double> low = ZeroPhaseLowPass(v, x, tau_s);
  for (size_t i = 0; i < x.size(); ++i) x[i] -= low[i];
  return x;
}

// The IMU pitch's response to the car's acceleration, rad per point: k (a_lp - mean a_lp), a_lp
// accel x less the IMU pitch's gravity low-passed over m.pitch_response_time_s (causal first
// order, as an AHRS's filter runs), k the least-squares gain of theta_imu - theta_g on a_lp, both
// high-passed over m.pitch_response_highpass_s (theta_g drifts with the gyro's bias). Less the
// mean, so that the constant pitch error stays the levelling's and b_a's. Empty where the fit
// explains less than m.pitch_response_min_r2 of the difference (too little acceleration).
std::vector<double> PitchResponse(const std::vector<ImuPoint>& v,
                                  const std::vector<double>& imu_pitch,
                                  const std::vector<double>& gyro, const SmootherModelOptions& m,
                                  std::string* note) {
  const size_t n = v.size();
  auto forward = [&](size_t i) { return v[i].ax - v[i].g_sin_pitch; };
  std::vector<double> a_lp(n), diff(n);
  double state = forward(0), mean = 0;
  for (size_t i = 0; i < n; ++i) {
    if (i > 0) {
      const double k = 1.0 - std::exp(-(v[i].t - v[i - 1].t) / m.pitch_response_time_s);
      state += k * (forward(i) - state);
    }
    a_lp[i] = state;
    mean += state / n;
    diff[i] = imu_pitch[i] - gyro[i];
  }
  const std::vector<double> hd = HighPass(v, diff, m.pitch_response_highpass_s);
  const std::vector<double> ha = HighPass(v, a_lp, m.pitch_response_highpass_s);
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t i = 0; i < n; ++i) {
    sxy += hd[i] * ha[i];
    sxx += ha[i] * ha[i];
    syy += hd[i] * hd[i];
  }
  const double gain = sxy / sxx, r2 = sxy * sxy / (sxx * syy);
  const std::string fit = Printf(
      "the IMU's pitch follows the acceleration of the last %.0f s by %.2f deg per m/s^2 "
      "(R^2 %.2f against the gyro's pitch)",
      m.pitch_response_time_s, gain / kDeg, r2);
  if (!std::isfinite(gain) || !(r2 >= m.pitch_response_min_r2)) {
    *note = "pitch: " + fit + "; too little to take out";
    return {};
  }
  *note = "pitch: " + fit + "; taken out of the pitch the gyro's is held to";
  std::vector<double> response(n);
  for (size_t i = 0; i < n; ++i) response[i] = gain * (a_lp[i] - mean);
  return response;
}

}  // namespace

void GyroAidedPitch(const SmootherModelOptions& m, double max_gap_s, std::vector<ImuPoint>* imu,
                    std::string* note) {
  std::vector<ImuPoint>& v = *imu;
  const size_t n = v.size();
  std::vector<double> gyro(n, 0.0), imu_pitch(n), ref(n);
  for (size_t i = 0; i < n; ++i) imu_pitch[i] = ImuPitch(v[i]);
  for (size_t i = 1; i < n; ++i) {
    const double dt = v[i].t - v[i - 1].t;
    const double r0 = v[i - 1].pitch_rate, r1 = v[i].pitch_rate;
    const bool step = std::isfinite(r0) && std::isfinite(r1) && dt <= max_gap_s;
    gyro[i] = gyro[i - 1] + (step ? 0.5 * (r0 + r1) * dt : 0.0);
  }
  note->clear();
  const std::vector<double> response = m.pitch_response_time_s > 0
                                           ? PitchResponse(v, imu_pitch, gyro, m, note)
                                           : std::vector<double>();
  for (size_t i = 0; i < n; ++i)
    ref[i] = imu_pitch[i] - gyro[i] - (response.empty() ? 0.0 : response[i]);
  const std::vector<double> low = ZeroPhaseLowPass(v, ref, m.gyro_pitch_tau_s);
  for (size_t i = 0; i < n; ++i) {
    const double pitch = gyro[i] + low[i];
    v[i].pitch += pitch - imu_pitch[i];  // the levelling pitch, shifted as the IMU's was
    v[i].g_sin_pitch = kGravity * std::sin(pitch);
  }
}

}  // namespace smoother
}  // namespace navfuse
