// The baseline's files: trajectory.csv rows and the per-epoch CSVs.
#include <algorithm>
#include <cmath>
#include <utility>

#include "estimator/classical/baseline.h"
#include "estimator/common/decimation.h"
#include "estimator/common/numeric.h"
#include "estimator/common/text_output.h"

namespace navfuse {
namespace {

double Deg(double rad) { return std::isfinite(rad) ? rad * 180.0 / kPi : kNaN; }

// A simple CSV: header then the given rows of numbers (NaN written as empty).
Status WriteCsv(const std::string& path, const std::vector<std::string>& header,
                const std::vector<const std::vector<double>*>& cols,
                const std::vector<size_t>& rows) {
  std::string s;
  s.reserve(16 * header.size() * (rows.size() + 1));
  for (size_t c = 0; c < header.size(); ++c) s.append(c ? "," : "").append(header[c]);
  s += '\n';
  for (size_t k : rows) {
    for (size_t c = 0; c < cols.size(); ++c) {
      if (c) s += ',';
      const double v = (*cols[c])[k];
      if (!std::isfinite(v)) continue;
      if (c == 0) {
        AppendFixed(&s, v, 6);
      } else {
        AppendGeneral(&s, v, 9);
      }
    }
    s += '\n';
  }
  return WriteTextFile(path, s);
}

std::vector<double> ToDeg(const std::vector<double>& v) {
  std::vector<double> out(v.size());
  for (size_t i = 0; i < v.size(); ++i) out[i] = Deg(v[i]);
  return out;
}

}  // namespace

Trajectory BaselineTrajectory(const BaselineResult& r, double interval_s) {
  const BaselineSeries& s = r.series;
  Trajectory t;
  t.extra_columns = {"mag_heading_raw_deg", "mag_heading_cal_deg", "gyro_heading_deg",
                     "vn100_yaw_deg",       "gyro_z_rad_s",        "gyro_bias_rad_s",
                     "speed_gps_m_s",       "stationary"};
  size_t k0 = 0;
  while (k0 < s.t_s.size() && !std::isfinite(s.dr_east_m[k0])) ++k0;
  const std::vector<size_t> rows = DecimatedRows(s.t_s, interval_s);
  t.rows.reserve(rows.size());
  for (size_t k : rows) {
    TrajectoryRow row;
    row.time_s = s.t_s[k];
    size_t kk = std::max(k, std::min(k0, s.t_s.size() - 1));  // before the start: held there
    row.east_m = s.dr_east_m[kk];
    row.north_m = s.dr_north_m[kk];
    if (r.has_gps) {
      Eigen::Vector3d ll = r.frame.ToGeodetic(Eigen::Vector3d(row.east_m, row.north_m, 0));
      row.lat_deg = ll.x();
      row.lon_deg = ll.y();
    } else {
      row.lat_deg = row.lon_deg = kNaN;
    }
    row.heading_deg = Deg(s.filter_heading_rad[k]);
    row.speed_m_s = s.speed_accel_m_s[k];
    row.extra = {Deg(s.mag_heading_raw_rad[k]),
                 Deg(s.mag_heading_cal_rad[k]),
                 Deg(s.gyro_heading_rad[k]),
                 Deg(s.vn_yaw_rad[k]),
                 s.gyro_z_rad_s[k],
                 s.gyro_bias_rad_s[k],
                 s.speed_gps_m_s[k],
                 double(s.stationary[k])};
    t.rows.push_back(std::move(row));
  }
  return t;
}

Status WriteBaselineCsvs(const BaselineResult& r, const std::string& dir, double interval_s) {
  const BaselineSeries& s = r.series;
  const size_t n = s.t_s.size();
  const std::vector<size_t> rows = DecimatedRows(s.t_s, interval_s);
  Status st = WriteTrajectoryCsv(BaselineTrajectory(r, interval_s), dir + "/trajectory.csv");
  if (!st.ok()) return st;
  std::vector<double> raw = ToDeg(s.mag_heading_raw_rad), cal = ToDeg(s.mag_heading_cal_rad),
                      gyro = ToDeg(s.gyro_heading_rad), filt = ToDeg(s.filter_heading_rad),
                      vn = ToDeg(s.vn_yaw_rad), roll = ToDeg(s.roll_rad),
                      pitch = ToDeg(s.pitch_rad);
  st = WriteCsv(dir + "/headings.csv",
                {"time_s", "mag_heading_raw_deg", "mag_heading_cal_deg", "mag_field_cal_gauss",
                 "gyro_heading_deg", "filter_heading_deg", "vn100_yaw_deg", "roll_deg", "pitch_deg",
                 "gyro_z_rad_s", "gyro_bias_rad_s"},
                {&s.t_s, &raw, &cal, &s.mag_field_cal_gauss, &gyro, &filt, &vn, &roll, &pitch,
                 &s.gyro_z_rad_s, &s.gyro_bias_rad_s},
                rows);
  if (!st.ok()) return st;
  std::vector<double> stat(n);
  for (size_t k = 0; k < n; ++k) stat[k] = s.stationary[k];
  st = WriteCsv(
      dir + "/velocity.csv",
      {"time_s", "accel_x_m_s2", "accel_bias_m_s2", "stationary", "speed_accel_m_s",
       "speed_gps_m_s", "dr_east_m", "dr_north_m", "dr_gps_speed_east_m", "dr_gps_speed_north_m"},
      {&s.t_s, &s.accel_x_m_s2, &s.accel_bias_m_s2, &stat, &s.speed_accel_m_s, &s.speed_gps_m_s,
       &s.dr_east_m, &s.dr_north_m, &s.dr_gps_east_m, &s.dr_gps_north_m},
      rows);
  if (!st.ok()) return st;
  st = WriteCsv(
      dir + "/lateral.csv",
      {"time_s", "accel_y_m_s2", "accel_y_smooth_m_s2", "omega_v_m_s2", "yaw_accel_rad_s2"},
      {&s.t_s, &s.accel_y_m_s2, &s.accel_y_smooth_m_s2, &s.omega_v_m_s2, &s.yaw_accel_rad_s2},
      rows);
  if (!st.ok()) return st;
  const GpsSeries& g = r.gps;
  std::vector<double> course = ToDeg(g.course_rad), rmc(g.t_s.size());
  for (size_t i = 0; i < g.t_s.size(); ++i) rmc[i] = g.from_rmc[i];
  return WriteCsv(
      dir + "/gps.csv",
      {"time_s", "lat_deg", "lon_deg", "east_m", "north_m", "speed_m_s", "course_deg", "from_rmc"},
      {&g.t_s, &g.lat_deg, &g.lon_deg, &g.east_m, &g.north_m, &g.speed_m_s, &course, &rmc},
      DecimatedRows(g.t_s, 0));
}

}  // namespace navfuse
