#include "estimator/screening/handedness.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "estimator/common/numeric.h"

namespace navfuse {
namespace {

constexpr double kEarthRadiusM = 6371000.0;
constexpr double kMinSpeedMS = 3.0;          // course is noise below this
constexpr double kMaxFixGapS = 3.0;          // pairs of fixes further apart are not differenced
constexpr double kMaxCourseRate = 1.5;       // rad/s; larger is a GPS jump, not a turn
constexpr size_t kMinPairs = 20;             // course-rate samples needed for a verdict
constexpr double kMirrorCorrelation = -0.5;  // at or below: the track is mirrored
constexpr double kSameCorrelation = 0.5;     // at or above: the handedness agrees

struct Rates {
  std::vector<double> gps, gyro;  // rad/s, one per pair of successive course segments
};

// +1 when gyro z turns the way the course does (z down: at rest accel z is about -g), else -1.
double GyroSign(const Drive& drive) {
  std::vector<double> az;
  for (const ImuSample& s : drive.imu)
    if (std::isfinite(s.accel_m_s2.z())) az.push_back(s.accel_m_s2.z());
  return Median(az) > 5 ? -1.0 : 1.0;
}

Rates CourseAndGyroRates(const Drive& drive) {
  const double gyro_sign = GyroSign(drive);
  std::vector<double> t_imu(drive.imu.size()), cum(drive.imu.size() + 1, 0.0);
  for (size_t i = 0; i < drive.imu.size(); ++i) {
    t_imu[i] = drive.imu[i].t_s;
    const double w = drive.imu[i].gyro_rad_s.z();
    cum[i + 1] = cum[i] + (std::isfinite(w) ? w : 0.0);
  }
  const double cos_lat = std::cos(drive.gps.front().lat_deg * kDeg);
  struct Segment {
    double t_mid, course;
  };
  std::vector<Segment> seg;
  for (size_t i = 0; i + 1 < drive.gps.size(); ++i) {
    const GpsFix& a = drive.gps[i];
    const GpsFix& b = drive.gps[i + 1];
    const double dt = b.t_s - a.t_s;
    if (!(dt > 0.2 && dt <= kMaxFixGapS)) continue;
    const double de = (b.lon_deg - a.lon_deg) * kDeg * cos_lat * kEarthRadiusM;
    const double dn = (b.lat_deg - a.lat_deg) * kDeg * kEarthRadiusM;
    if (std::hypot(de, dn) / dt < kMinSpeedMS) continue;
    seg.push_back({0.5 * (a.t_s + b.t_s), std::atan2(de, dn)});
  }
  Rates r;
  for (size_t i = 0; i + 1 < seg.size(); ++i) {
    const double dt = seg[i + 1].t_mid - seg[i].t_mid;
    if (!(dt > 0.2 && dt <= kMaxFixGapS)) continue;
    const double rate = std::remainder(seg[i + 1].course - seg[i].course, 2 * kPi) / dt;
    if (std::abs(rate) > kMaxCourseRate) continue;
    const size_t lo = std::lower_bound(t_imu.begin(), t_imu.end(), seg[i].t_mid) - t_imu.begin();
    const size_t hi =
        std::lower_bound(t_imu.begin(), t_imu.end(), seg[i + 1].t_mid) - t_imu.begin();
    if (hi < lo + 3) continue;
    r.gps.push_back(rate);
    r.gyro.push_back(gyro_sign * (cum[hi] - cum[lo]) / static_cast<double>(hi - lo));
  }
  return r;
}

}  // namespace

GpsHandedness CheckGpsHandedness(const Drive& drive) {
  GpsHandedness res;
  if (drive.gps.size() < 3 || drive.imu.size() < 10) return res;
  const Rates r = CourseAndGyroRates(drive);
  res.pairs = r.gps.size();
  if (res.pairs < kMinPairs) return res;
  const double n = static_cast<double>(res.pairs);
  double mx = 0, my = 0;
  for (size_t i = 0; i < res.pairs; ++i) {
    mx += r.gps[i] / n;
    my += r.gyro[i] / n;
  }
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t i = 0; i < res.pairs; ++i) {
    sxy += (r.gps[i] - mx) * (r.gyro[i] - my);
    sxx += (r.gps[i] - mx) * (r.gps[i] - mx);
    syy += (r.gyro[i] - my) * (r.gyro[i] - my);
  }
  if (!(sxx > 0 && syy > 0)) return res;
  res.correlation = sxy / std::sqrt(sxx * syy);
  res.decided = res.correlation <= kMirrorCorrelation || res.correlation >= kSameCorrelation;
  res.mirrored = res.correlation <= kMirrorCorrelation;
  return res;
}

GpsHandedness MendGpsHandedness(Drive* drive) {
  const GpsHandedness check = CheckGpsHandedness(*drive);
  if (check.mirrored)
    for (GpsFix& f : drive->gps) f.lon_deg = -f.lon_deg;
  return check;
}

}  // namespace navfuse
