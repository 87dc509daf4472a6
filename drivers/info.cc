#include "drivers/info.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>

namespace navfuse {
namespace {

std::string IsoTime(double t_s) {
  if (!std::isfinite(t_s)) return "-";
  std::time_t tt = static_cast<std::time_t>(std::floor(t_s));
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char b[64];
  std::snprintf(b, sizeof b, "%04d-%02d-%02dT%02d:%02d:%06.3fZ", tm.tm_year + 1900, tm.tm_mon + 1,
                tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec + (t_s - std::floor(t_s)));
  return b;
}

// Strips the specifics (numbers in parentheses) so that rejects group by kind.
std::string ReasonKind(const std::string& reason) {
  size_t p = reason.find(" (");
  return p == std::string::npos ? reason : reason.substr(0, p);
}

nlohmann::json StatsJson(const StreamStats& st) {
  nlohmann::json gaps = nlohmann::json::array();
  for (const auto& g : st.gaps) gaps.push_back({{"start_s", g.start_s}, {"length_s", g.length_s}});
  return {{"count", st.count},
          {"first_s", std::isfinite(st.first_s) ? nlohmann::json(st.first_s) : nlohmann::json()},
          {"last_s", std::isfinite(st.last_s) ? nlohmann::json(st.last_s) : nlohmann::json()},
          {"start_utc", IsoTime(st.first_s)},
          {"duration_s", st.duration_s},
          {"rate_hz", st.mean_rate_hz},
          {"median_dt_s",
           std::isfinite(st.median_dt_s) ? nlohmann::json(st.median_dt_s) : nlohmann::json()},
          {"gaps", gaps}};
}

struct Range {
  double lo = INFINITY, hi = -INFINITY;
  void Add(double v) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  bool valid() const { return lo <= hi; }
  nlohmann::json Json() const {
    return valid() ? nlohmann::json::array({lo, hi}) : nlohmann::json();
  }
};

}  // namespace

nlohmann::json DriveInfoJson(const Drive& d, const InfoOptions& o) {
  nlohmann::json j;
  j["sources"] = d.sources;
  j["origin"] = d.origin;
  nlohmann::json imu = StatsJson(ImuStats(d, o.gap_threshold_s));
  Range mag, gyro_z, accel_x, accel_z;
  for (const auto& s : d.imu) {
    mag.Add(s.mag_gauss.norm());
    gyro_z.Add(s.gyro_rad_s.z());
    accel_x.Add(s.accel_m_s2.x());
    accel_z.Add(s.accel_m_s2.z());
  }
  imu["mag_norm_gauss"] = mag.Json();
  imu["gyro_z_rad_s"] = gyro_z.Json();
  imu["accel_x_m_s2"] = accel_x.Json();
  imu["accel_z_m_s2"] = accel_z.Json();
  imu["mag_units_found"] = d.mag_units_found;
  j["imu"] = imu;

  nlohmann::json gps = StatsJson(GpsStats(d, o.gap_threshold_s));
  std::map<int, size_t> quality;
  Range sats, hdop, speed, lat, lon;
  size_t with_speed = 0;
  for (const auto& f : d.gps) {
    quality[f.fix_quality]++;
    if (f.satellites >= 0) sats.Add(f.satellites);
    hdop.Add(f.hdop);
    speed.Add(f.speed_m_s);
    lat.Add(f.lat_deg);
    lon.Add(f.lon_deg);
    with_speed += f.has_speed();
  }
  nlohmann::json q = nlohmann::json::object();
  for (auto& [k, v] : quality) q[std::to_string(k)] = v;
  gps["fix_quality"] = q;
  gps["satellites"] = sats.Json();
  gps["hdop"] = hdop.Json();
  gps["lat_deg"] = lat.Json();
  gps["lon_deg"] = lon.Json();
  gps["with_speed"] = with_speed;
  gps["speed_m_s"] = speed.Json();
  gps["no_fix"] = d.no_fix_count;
  gps["duplicates_dropped"] = d.duplicates_dropped;
  j["gps"] = gps;

  std::map<std::string, std::vector<const RejectedLine*>> by_reason;
  for (const auto& r : d.rejects) by_reason[ReasonKind(r.reason)].push_back(&r);
  nlohmann::json rej = nlohmann::json::object();
  for (auto& [reason, v] : by_reason) {
    nlohmann::json ex = nlohmann::json::array();
    for (size_t i = 0; i < v.size() && i < o.max_examples; ++i) {
      ex.push_back({{"source", v[i]->source}, {"line", v[i]->line}, {"text", v[i]->text}});
    }
    rej[reason] = {{"count", v.size()}, {"examples", ex}};
  }
  j["rejected"] = {{"count", d.rejects.size()}, {"by_reason", rej}};
  j["lines"] = d.lines.size();
  j["ignored_sentences"] = d.ignored_sentences;
  j["time_backwards"] = d.time_backwards;
  j["reencoded"] = d.reencoded;
  j["notes"] = d.notes;
  return j;
}

std::string DriveInfoText(const Drive& d, const InfoOptions& o) {
  nlohmann::json j = DriveInfoJson(d, o);
  std::string out;
  char b[512];
  auto line = [&](const std::string& s) { out += s + "\n"; };
  for (const auto& s : d.sources) line("source: " + s);
  auto stream = [&](const char* name, const nlohmann::json& s, const char* unit) {
    size_t count = s["count"].get<size_t>();
    if (count == 0) {
      std::snprintf(b, sizeof b, "%s: none", name);
      line(b);
      return;
    }
    std::snprintf(b, sizeof b, "%s: %zu %s, %.2f Hz (median interval %.4f s), %.1f s, %s .. %s",
                  name, count, unit, s["rate_hz"].get<double>(),
                  s["median_dt_s"].is_null() ? 0.0 : s["median_dt_s"].get<double>(),
                  s["duration_s"].get<double>(), s["start_utc"].get<std::string>().c_str(),
                  IsoTime(s["last_s"].get<double>()).c_str());
    line(b);
    const auto& gaps = s["gaps"];
    if (gaps.empty()) {
      std::snprintf(b, sizeof b, "  gaps over %.1f s: none", o.gap_threshold_s);
      line(b);
    } else {
      double longest = 0;
      for (const auto& g : gaps) longest = std::max(longest, g["length_s"].get<double>());
      std::snprintf(b, sizeof b, "  gaps over %.1f s: %zu (longest %.2f s)", o.gap_threshold_s,
                    gaps.size(), longest);
      line(b);
      for (size_t i = 0; i < gaps.size() && i < 5; ++i) {
        std::snprintf(b, sizeof b, "    %.2f s after %s", gaps[i]["length_s"].get<double>(),
                      IsoTime(gaps[i]["start_s"].get<double>()).c_str());
        line(b);
      }
    }
  };
  const auto& imu = j["imu"];
  stream("imu", imu, "samples");
  if (imu["count"].get<size_t>() > 0) {
    auto r = [&](const char* key, int i) { return imu[key][i].get<double>(); };
    std::snprintf(b, sizeof b,
                  "  magnetometer: %s; |m| %.3f..%.3f G; gyro z %.3f..%.3f rad/s; accel x "
                  "%.2f..%.2f, z %.2f..%.2f m/s^2",
                  d.mag_units_found.c_str(), r("mag_norm_gauss", 0), r("mag_norm_gauss", 1),
                  r("gyro_z_rad_s", 0), r("gyro_z_rad_s", 1), r("accel_x_m_s2", 0),
                  r("accel_x_m_s2", 1), r("accel_z_m_s2", 0), r("accel_z_m_s2", 1));
    line(b);
  }
  const auto& gps = j["gps"];
  stream("gps", gps, "fixes");
  if (gps["count"].get<size_t>() > 0) {
    std::string q;
    for (auto& [k, v] : gps["fix_quality"].items()) {
      q += (q.empty() ? "" : ", ") + std::string("quality ") + k + ": " +
           std::to_string(v.get<size_t>());
    }
    std::string sats = gps["satellites"].is_null()
                           ? "unknown"
                           : std::to_string(gps["satellites"][0].get<int>()) + "-" +
                                 std::to_string(gps["satellites"][1].get<int>());
    std::string hdop = "unknown";
    if (!gps["hdop"].is_null()) {
      std::snprintf(b, sizeof b, "%.2f-%.2f", gps["hdop"][0].get<double>(),
                    gps["hdop"][1].get<double>());
      hdop = b;
    }
    std::snprintf(b, sizeof b, "  %s; satellites %s; HDOP %s; with speed/course: %zu", q.c_str(),
                  sats.c_str(), hdop.c_str(), gps["with_speed"].get<size_t>());
    line(b);
  }
  std::snprintf(b, sizeof b, "  no-fix sentences: %zu; repeated rows dropped: %zu", d.no_fix_count,
                d.duplicates_dropped);
  line(b);
  std::snprintf(b, sizeof b, "ignored sentences (types not used): %zu", d.ignored_sentences);
  line(b);
  std::snprintf(b, sizeof b, "rejected: %zu", d.rejects.size());
  line(b);
  for (auto& [reason, v] : j["rejected"]["by_reason"].items()) {
    std::snprintf(b, sizeof b, "  %s: %zu", reason.c_str(), v["count"].get<size_t>());
    line(b);
    for (const auto& ex : v["examples"]) {
      line("    " + ex["source"].get<std::string>() + ":" +
           std::to_string(ex["line"].get<int64_t>()) + ": " + ex["text"].get<std::string>());
    }
  }
  for (const auto& n : d.notes) line("note: " + n);
  return out;
}

}  // namespace navfuse
