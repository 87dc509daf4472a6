#include "drivers/field_picker.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <set>

namespace navfuse {
namespace {

// "IMU.angular_velocity.x" -> "imu_angular_velocity_x"; "field.header.stamp" -> "header_stamp";
// "%time" -> "time".
std::string Canonical(std::string_view name) {
  std::string s;
  s.reserve(name.size());
  for (char c : name) {
    unsigned char u = static_cast<unsigned char>(c);
    if (std::isalnum(u)) {
      s += static_cast<char>(std::tolower(u));
    } else if (c == '[') {
      s += '_';
    } else if (!s.empty() && s.back() != '_' && c != ']') {
      s += '_';
    }
  }
  while (!s.empty() && s.back() == '_') s.pop_back();
  if (s.rfind("field_", 0) == 0) s.erase(0, 6);
  return s;
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  if (suffix.size() > s.size()) return false;
  if (s.compare(s.size() - suffix.size(), suffix.size(), suffix) != 0) return false;
  // A whole component: the suffix starts the name or follows a '_'.
  return s.size() == suffix.size() || s[s.size() - suffix.size() - 1] == '_';
}

struct RoleRule {
  const char* role;
  std::vector<const char*> suffixes;  // matched against the canonical name, first match wins
};

// The names seen in the datasets and in sensor_msgs, most specific first.
const std::vector<RoleRule>& Rules() {
  static const std::vector<RoleRule> rules = {
      {"gyro_x", {"angular_velocity_x", "gyro_x", "gyr_x", "gyroscope_x", "gyrox"}},
      {"gyro_y", {"angular_velocity_y", "gyro_y", "gyr_y", "gyroscope_y", "gyroy"}},
      {"gyro_z", {"angular_velocity_z", "gyro_z", "gyr_z", "gyroscope_z", "gyroz"}},
      {"accel_x",
       {"linear_acceleration_x", "accel_x", "acc_x", "acceleration_x", "accelerometer_x",
        "accelx"}},
      {"accel_y",
       {"linear_acceleration_y", "accel_y", "acc_y", "acceleration_y", "accelerometer_y",
        "accely"}},
      {"accel_z",
       {"linear_acceleration_z", "accel_z", "acc_z", "acceleration_z", "accelerometer_z",
        "accelz"}},
      {"mag_x", {"magnetic_field_x", "mag_field_x", "magnetometer_x", "mag_x", "magx"}},
      {"mag_y", {"magnetic_field_y", "mag_field_y", "magnetometer_y", "mag_y", "magy"}},
      {"mag_z", {"magnetic_field_z", "mag_field_z", "magnetometer_z", "mag_z", "magz"}},
      {"yaw", {"yaw", "yaw_deg"}},
      {"pitch", {"pitch", "pitch_deg"}},
      {"roll", {"roll", "roll_deg"}},
      {"qx", {"orientation_x", "quaternion_x"}},
      {"qy", {"orientation_y", "quaternion_y"}},
      {"qz", {"orientation_z", "quaternion_z"}},
      {"qw", {"orientation_w", "quaternion_w"}},
      {"lat", {"latitude", "lat", "latitude_deg", "lat_deg"}},
      {"lon", {"longitude", "lon", "lng", "longitude_deg", "lon_deg"}},
      {"alt", {"altitude", "alt", "altitude_m", "alt_m"}},
      {"hdop", {"hdop"}},
      {"fix", {"fix_quality", "gps_quality", "quality"}},
      {"navsat_status", {"status_status"}},
      {"sats", {"satellites", "num_sats", "numsats", "sats", "satellites_used"}},
      {"speed", {"speed", "speed_m_s", "ground_speed"}},
      {"course", {"course", "course_deg", "track", "heading_gps"}},
      // UTC time of the fix as "hh:mm:ss[.s]" or hhmmss[.s] (bagpy GPS exports: "UTC").
      {"utc_tod", {"utc", "utc_time", "time_utc"}},
      // Header stamps (the first header of a message is its own; nested ones come later).
      {"hdr_sec", {"header_stamp_secs", "header_stamp_sec"}},
      {"hdr_nsec", {"header_stamp_nsecs", "header_stamp_nanosec"}},
      {"hdr_ns", {"header_stamp"}},
      // Record-time columns of exports.
      {"rec_time", {"time", "timestamps", "timestamp", "stamp", "t", "time_s", "unix_time"}},
      {"rec_sec", {"sec", "secs"}},
      {"rec_nsec", {"nsec", "nsecs", "nanosec"}},
  };
  return rules;
}

const std::set<std::string>& UserRoles() {
  static const std::set<std::string> roles = {
      "t",     "t_sec", "t_nsec",  "t_ns",    "yaw",     "pitch",  "roll",   "mag_x",
      "mag_y", "mag_z", "accel_x", "accel_y", "accel_z", "gyro_x", "gyro_y", "gyro_z",
      "qx",    "qy",    "qz",      "qw",      "lat",     "lon",    "alt",    "hdop",
      "fix",   "sats",  "speed",   "course",  "sentence"};
  return roles;
}

// Names of text fields that hold a raw sentence in the exports we know.
bool SentenceName(const std::string& canon) {
  static const std::vector<std::string> names = {
      "raw",  "gpgga_read", "vnymr",  "sentence", "nmea", "gpgga",   "raw_data",
      "data", "read",       "string", "line",     "gga",  "imu_read"};
  for (const auto& n : names) {
    if (canon == n || EndsWith(canon, n)) return true;
  }
  return false;
}

// Seconds in any of the units exports use, to Unix nanoseconds; 0 if not plausible Unix time.
int64_t PlausibleUnixNs(double v) {
  if (!std::isfinite(v) || v <= 0) return 0;
  double s = v;
  if (v > 1e17) {
    s = v * 1e-9;  // ns
  } else if (v > 1e14) {
    s = v * 1e-6;  // us
  } else if (v > 1e11) {
    s = v * 1e-3;  // ms
  }
  if (s < 1e8 || s > 1e10) return 0;  // 1973 .. 2286
  return std::llround(s * 1e9);
}

// A seconds + nanoseconds pair (ROS time) to Unix nanoseconds; 0 unless the seconds are
// plausible Unix seconds and the nanoseconds a finite part of a second or so (any other value
// would overflow int64).
int64_t SecNsecToNs(double sec, double nsec) {
  if (!std::isfinite(sec) || sec < 1e8 || sec > 1e10) return 0;
  if (std::isfinite(nsec) && std::fabs(nsec) > 1e10) return 0;
  return static_cast<int64_t>(sec) * 1000000000LL + (std::isfinite(nsec) ? std::llround(nsec) : 0);
}

// A UTC time-of-day cell, "19:13:30[.5]" or 191330[.5], in seconds of day; NaN otherwise.
double TimeOfDayCell(const FieldValue& v) {
  double h = kNaN, m = kNaN, sec = kNaN;
  if (v.is_text) {
    int hh = 0, mm = 0, used = 0;
    if (std::sscanf(v.text.c_str(), "%d:%d:%n", &hh, &mm, &used) != 2 || used == 0) return kNaN;
    char* end = nullptr;
    sec = std::strtod(v.text.c_str() + used, &end);
    if (end == v.text.c_str() + used) return kNaN;
    h = hh, m = mm;
  } else if (std::isfinite(v.number) && v.number >= 0) {
    h = std::floor(v.number / 10000), m = std::floor(std::fmod(v.number, 10000) / 100);
    sec = std::fmod(v.number, 100);
  }
  if (!(h >= 0 && h < 24 && m >= 0 && m < 60 && sec >= 0 && sec < 61)) return kNaN;
  return h * 3600 + m * 60 + sec;
}

// The names of FieldPicker::Role, in its order.
constexpr const char* kRoleNames[] = {
    "rec_sec",  "rec_nsec", "t_sec",  "hdr_sec", "hdr_nsec", "hdr_ns",
    "rec_time", "sentence", "gyro_x", "gyro_y",  "gyro_z",   "accel_x",
    "accel_y",  "accel_z",  "mag_x",  "mag_y",   "mag_z",    "yaw",
    "pitch",    "roll",     "qx",     "qy",      "qz",       "qw",
    "lat",      "lon",      "alt",    "hdop",    "fix",      "navsat_status",
    "sats",     "speed",    "course", "utc_tod",
};

}  // namespace

std::string ParseColumnMap(std::string_view spec, ColumnMap* out) {
  size_t start = 0;
  while (start <= spec.size()) {
    size_t comma = spec.find(',', start);
    std::string_view item =
        spec.substr(start, comma == std::string_view::npos ? spec.size() - start : comma - start);
    start = comma == std::string_view::npos ? spec.size() + 1 : comma + 1;
    if (item.empty()) continue;
    size_t eq = item.find('=');
    if (eq == std::string_view::npos || eq == 0 || eq + 1 == item.size())
      return "expected role=column, got '" + std::string(item) + "'";
    std::string role(item.substr(0, eq));
    std::string column(item.substr(eq + 1));
    if (role == "mag_unit") {
      if (column == "tesla" || column == "T") {
        out->mag_unit = MagUnit::kTesla;
      } else if (column == "gauss" || column == "G") {
        out->mag_unit = MagUnit::kGauss;
      } else if (column == "uT" || column == "microtesla") {
        out->mag_unit = MagUnit::kMicrotesla;
      } else if (column == "mG" || column == "milligauss") {
        out->mag_unit = MagUnit::kMilligauss;
      } else {
        return "mag_unit must be tesla, gauss, uT or mG, got '" + column + "'";
      }
      continue;
    }
    if (!UserRoles().count(role)) return "unknown role '" + role + "'";
    out->role_to_column[role] = column;
  }
  return {};
}

FieldPicker::FieldPicker(const std::vector<std::string>& names, std::string_view context,
                         const ColumnMap* user)
    : names_(names) {
  std::string ctx = Canonical(context);
  if (user) mag_unit_ = user->mag_unit;
  std::vector<std::string> canon;
  canon.reserve(names.size());
  for (const auto& n : names) canon.push_back(Canonical(n));

  if (user && !user->empty()) {
    for (const auto& [role, column] : user->role_to_column) {
      for (size_t i = 0; i < names.size(); ++i) {
        if (names[i] == column || canon[i] == Canonical(column)) {
          role_index_[role] = static_cast<int>(i);
          break;
        }
      }
    }
    // Map user roles onto the internal ones.
    if (role_index_.count("t")) role_index_["rec_time"] = role_index_["t"];
    if (role_index_.count("t_ns")) role_index_["rec_time"] = role_index_["t_ns"];
    if (role_index_.count("t_sec")) role_index_["rec_sec"] = role_index_["t_sec"];
    if (role_index_.count("t_nsec")) role_index_["rec_nsec"] = role_index_["t_nsec"];
  } else {
    for (const auto& rule : Rules()) {
      for (const char* suffix : rule.suffixes) {
        int found = -1;
        for (size_t i = 0; i < canon.size() && found < 0; ++i) {
          // Exact component names first ("time" must not match "elapsed_time").
          bool exact = canon[i] == suffix;
          bool tail =
              !exact && std::string(rule.role).rfind("rec_", 0) != 0 && EndsWith(canon[i], suffix);
          if (exact || tail) found = static_cast<int>(i);
        }
        if (found >= 0) {
          role_index_[rule.role] = found;
          break;
        }
      }
    }
    for (size_t i = 0; i < canon.size(); ++i) {
      if (SentenceName(canon[i])) {
        role_index_["sentence"] = static_cast<int>(i);
        break;
      }
    }
  }

  auto has = [&](std::initializer_list<const char*> roles) {
    for (const char* r : roles) {
      if (!role_index_.count(r)) return false;
    }
    return true;
  };
  bool imu = has({"gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"});
  bool mag = has({"mag_x", "mag_y", "mag_z"});
  bool gps = has({"lat", "lon"});
  bool gps_hint = ctx.find("gps") != std::string::npos || ctx.find("fix") != std::string::npos ||
                  ctx.find("nav") != std::string::npos;
  std::string numbers;
  if (imu) {
    numeric_kind_ = Kind::kImuNumbers;
    numbers = std::string("VN-100 numbers (gyro, accel") + (mag ? ", mag" : "") +
              (has({"yaw", "pitch", "roll"})   ? ", yaw/pitch/roll"
               : has({"qx", "qy", "qz", "qw"}) ? ", orientation quaternion"
                                               : "") +
              ")";
  } else if (gps && (gps_hint || !mag)) {
    numeric_kind_ = Kind::kGpsNumbers;
    numbers = "GPS numbers (latitude, longitude" + std::string(has({"alt"}) ? ", altitude" : "") +
              (has({"hdop"}) ? ", HDOP" : "") + ")";
  } else if (mag) {
    numeric_kind_ = Kind::kMagNumbers;
    numbers = "magnetometer numbers";
  }
  if (role_index_.count("sentence")) {
    kind_ = Kind::kSentence;
    description_ = "raw sentence in field '" + names_[role_index_["sentence"]] + "'";
    if (numeric_kind_ != Kind::kNothing) description_ += ", else " + numbers;
  } else {
    kind_ = numeric_kind_;
    description_ = numbers;
  }
  if (kind_ == Kind::kNothing) description_ = "nothing recognisable";
  static_assert(std::size(kRoleNames) == kRoleCount);
  for (int r = 0; r < kRoleCount; ++r) at_[r] = Find(kRoleNames[r]);
}

int FieldPicker::Find(std::string_view role) const {
  auto it = role_index_.find(role);
  return it == role_index_.end() ? -1 : it->second;
}

std::string FieldPicker::Describe() const { return description_; }

double FieldPicker::Number(const std::vector<FieldValue>& values, Role role) const {
  const int i = At(role);
  if (i < 0 || static_cast<size_t>(i) >= values.size()) return kNaN;
  const FieldValue& v = values[i];
  if (v.is_text) {
    // Numbers written as text (CSV cells) are read here.
    if (v.text.empty()) return kNaN;
    char* end = nullptr;
    double x = std::strtod(v.text.c_str(), &end);
    return end == v.text.c_str() ? kNaN : x;
  }
  return v.number;
}

int64_t FieldPicker::ReceiveTimeNs(const std::vector<FieldValue>& values,
                                   int64_t fallback_t_ns) const {
  auto num = [&](Role role) { return Number(values, role); };
  int64_t t_ns = 0;
  if (At(kRecSec) >= 0 && At(kRecNsec) >= 0 && At(kTSec) >= 0) {
    t_ns = PlausibleUnixNs(num(kRecSec));
    double nsec = num(kRecNsec);
    if (t_ns && std::isfinite(nsec) && std::fabs(nsec) <= 1e10) t_ns += std::llround(nsec);
  }
  if (!t_ns && At(kHdrSec) >= 0) {
    double sec = num(kHdrSec), nsec = num(kHdrNsec);
    t_ns = SecNsecToNs(sec, nsec);
  }
  if (!t_ns && At(kHdrNs) >= 0) t_ns = PlausibleUnixNs(num(kHdrNs));
  if (!t_ns && At(kRecSec) >= 0 && At(kRecNsec) >= 0) {
    double sec = num(kRecSec), nsec = num(kRecNsec);
    t_ns = SecNsecToNs(sec, nsec);
  }
  if (!t_ns && At(kRecTime) >= 0) t_ns = PlausibleUnixNs(num(kRecTime));
  if (!t_ns) t_ns = fallback_t_ns;
  return t_ns;
}

const std::string* FieldPicker::Sentence(const std::vector<FieldValue>& values) const {
  const int si = At(kSentence);
  if (si >= 0 && static_cast<size_t>(si) < values.size() && values[si].is_text &&
      values[si].text.find('$') != std::string::npos)
    return &values[si].text;
  for (const auto& v : values) {
    if (v.is_text &&
        (v.text.find("$VN") != std::string::npos ||
         (v.text.find("$G") != std::string::npos && v.text.find('*') != std::string::npos)))
      return &v.text;
  }
  return nullptr;
}

void FieldPicker::AddImuNumbers(const std::vector<FieldValue>& values, int64_t t_ns,
                                const SourceRef& where, DriveBuilder* out) const {
  auto num = [&](Role role) { return Number(values, role); };
  constexpr double kDegToRad = M_PI / 180.0;
  ImuSample s;
  s.gyro_rad_s = {num(kGyroX), num(kGyroY), num(kGyroZ)};
  s.accel_m_s2 = {num(kAccelX), num(kAccelY), num(kAccelZ)};
  s.mag_gauss = {num(kMagX), num(kMagY), num(kMagZ)};
  if (At(kYaw) >= 0 && At(kPitch) >= 0 && At(kRoll) >= 0) {
    s.yaw_rad = num(kYaw) * kDegToRad;
    s.pitch_rad = num(kPitch) * kDegToRad;
    s.roll_rad = num(kRoll) * kDegToRad;
  } else if (At(kQw) >= 0) {
    double x = num(kQx), y = num(kQy), z = num(kQz), w = num(kQw);
    double n = std::sqrt(x * x + y * y + z * z + w * w);
    if (n > 0.5) {
      x /= n, y /= n, z /= n, w /= n;
      // Z-Y-X (yaw, pitch, roll) as the VN-100 reports them.
      s.yaw_rad = std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
      s.pitch_rad = std::asin(std::clamp(2 * (w * y - z * x), -1.0, 1.0));
      s.roll_rad = std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y));
    }
  }
  if (!s.gyro_rad_s.allFinite() || !s.accel_m_s2.allFinite()) {
    out->Reject(where, "IMU record with a missing or non-numeric gyro/accel value");
    return;
  }
  out->AddImu(t_ns, s, mag_unit_, where);
}

void FieldPicker::AddGpsNumbers(const std::vector<FieldValue>& values, int64_t t_ns,
                                const SourceRef& where, DriveBuilder* out) const {
  auto num = [&](Role role) { return Number(values, role); };
  GpsFix f;
  f.lat_deg = num(kLat);
  f.lon_deg = num(kLon);
  f.alt_m = num(kAlt);
  f.hdop = num(kHdop);
  double q = num(kFix);
  // Range-checked as doubles: casting a huge value to int is undefined.
  if (std::isfinite(q) && q >= -1 && q <= 99) f.fix_quality = static_cast<int>(q);
  double st = num(kNavsatStatus);  // NavSatStatus: -1 no fix, 0 fix, 1 SBAS, 2 GBAS
  if (std::isfinite(st) && !std::isfinite(q)) f.fix_quality = st < 0 ? 0 : (st > 0 ? 2 : 1);
  double sats = num(kSats);
  if (std::isfinite(sats) && sats >= 0 && sats <= 999) f.satellites = static_cast<int>(sats);
  f.speed_m_s = num(kSpeed);
  f.course_deg = num(kCourse);
  int ui = At(kUtcTod);
  if (ui >= 0 && static_cast<size_t>(ui) < values.size())
    f.time_of_day_s = TimeOfDayCell(values[ui]);
  out->AddGps(t_ns, f, where);
}

void FieldPicker::Add(const std::vector<FieldValue>& values, int64_t fallback_t_ns,
                      const SourceRef& where, DriveBuilder* out) const {
  const int64_t t_ns = ReceiveTimeNs(values, fallback_t_ns);
  // 1. A raw sentence, in the sentence column or in any text field.
  const std::string* sentence = Sentence(values);
  if (t_ns <= 0 && (sentence || kind_ != Kind::kNothing)) {
    out->Reject(where, "no usable receive time in the record");
    return;
  }
  if (sentence) {
    out->AddSentence(t_ns, *sentence, where);
    return;
  }
  if (kind_ == Kind::kSentence && numeric_kind_ == Kind::kNothing) {
    int i = At(kSentence);
    bool empty = i < 0 || static_cast<size_t>(i) >= values.size() || values[i].text.empty();
    out->Reject(where, empty ? "empty sentence field" : "sentence field holds no '$' sentence",
                i >= 0 && static_cast<size_t>(i) < values.size() ? values[i].text : "");
    return;
  }
  // 2. The numbers.
  if (numeric_kind_ == Kind::kImuNumbers) return AddImuNumbers(values, t_ns, where, out);
  if (numeric_kind_ == Kind::kMagNumbers) {
    Eigen::Vector3d m(Number(values, kMagX), Number(values, kMagY), Number(values, kMagZ));
    if (!m.allFinite()) {
      out->Reject(where, "magnetometer record with a non-numeric value");
      return;
    }
    out->AddMag(t_ns, m, mag_unit_, where);
    return;
  }
  if (numeric_kind_ == Kind::kGpsNumbers) return AddGpsNumbers(values, t_ns, where, out);
  out->Reject(where, "record holds no VN-100 or GPS data");
}

}  // namespace navfuse
