#include "drivers/sentences.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>

#include "drivers/decimal.h"
#include "drivers/fixed_decimal.h"
#include "drivers/format.h"

namespace navfuse {
namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr double kKnotsToMs = 1852.0 / 3600.0;
constexpr double kKmhToMs = 1000.0 / 3600.0;

// The fields of a sentence body split on ',': all are counted, the first kMaxFields kept (no
// parser reads further).
struct Fields {
  static constexpr size_t kMaxFields = 24;
  std::string_view kept[kMaxFields];
  size_t count = 0;
  size_t size() const { return count; }
  std::string_view operator[](size_t i) const { return kept[i]; }
};

Fields SplitFields(std::string_view s) {
  Fields out;
  size_t start = 0;
  while (true) {
    size_t comma = s.find(',', start);
    size_t end = comma == std::string_view::npos ? s.size() : comma;
    if (out.count < Fields::kMaxFields) out.kept[out.count] = s.substr(start, end - start);
    ++out.count;
    if (comma == std::string_view::npos) return out;
    start = comma + 1;
  }
}

// strtod's reading of a whole field (which also takes hexadecimal), for what from_chars refuses.
bool StrtodWhole(std::string_view f, double* v) {
  char buf[48];
  f.copy(buf, f.size());
  buf[f.size()] = '\0';
  char* end = nullptr;
  *v = std::strtod(buf, &end);
  return end == buf + f.size();
}

// A number field: true with *out set, or false for non-numeric text. Empty gives NaN (true).
bool ParseNumber(std::string_view f, double* out) {
  while (!f.empty() && f.front() == ' ') f.remove_prefix(1);
  while (!f.empty() && f.back() == ' ') f.remove_suffix(1);
  if (f.empty()) {
    *out = kNaN;
    return true;
  }
  if (f.size() > 40) return false;
  // from_chars reads what strtod reads, to the same double, except a leading '+', hexadecimal
  // and out-of-range values: those go to strtod.
  std::string_view digits = f;
  if (digits.size() > 1 && digits[0] == '+' && digits[1] != '+' && digits[1] != '-')
    digits.remove_prefix(1);
  double v;
  if (!ReadPlainDecimal(digits, &v)) {
    auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
    if (ec != std::errc() || ptr != digits.data() + digits.size()) {
      if (!StrtodWhole(f, &v)) return false;
    }
  }
  if (!std::isfinite(v)) return false;
  *out = v;
  return true;
}

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

// "hhmmss.sss" -> seconds of day.
bool ParseTimeOfDay(std::string_view f, double* out) {
  double v;
  if (!ParseNumber(f, &v)) return false;
  if (!std::isfinite(v)) {
    *out = kNaN;
    return true;
  }
  double hh = std::floor(v / 10000.0);
  double mm = std::floor((v - hh * 10000.0) / 100.0);
  double ss = v - hh * 10000.0 - mm * 100.0;
  if (hh < 0 || hh > 23 || mm > 59 || ss >= 61.0) return false;
  *out = hh * 3600.0 + mm * 60.0 + ss;
  return true;
}

// "ddmm.mmmm" + hemisphere -> degrees. Empty gives NaN.
bool ParseLatLon(std::string_view value, std::string_view hemi, bool is_lat, double* out) {
  double v;
  if (!ParseNumber(value, &v)) return false;
  if (!std::isfinite(v)) {
    *out = kNaN;
    return true;
  }
  double deg = std::floor(v / 100.0);
  double min = v - deg * 100.0;
  if (min >= 60.0 || v < 0) return false;
  double d = deg + min / 60.0;
  if (d > (is_lat ? 90.0 : 180.0)) return false;
  if (hemi == "S" || hemi == "W") {
    d = -d;
  } else if (!(hemi == "N" || hemi == "E")) {
    return false;
  }
  if ((is_lat && (hemi == "E" || hemi == "W")) || (!is_lat && (hemi == "N" || hemi == "S")))
    return false;
  *out = d;
  return true;
}

SentenceResult Fail(std::string why) {
  SentenceResult r;
  r.error = std::move(why);
  return r;
}

// The VN-100 reports yaw and roll within +-180 deg and pitch within +-90 deg; a field far
// outside (a corrupted digit string) would not even fit the sentence again. The index of the
// first of yaw, pitch, roll (degrees) out of range, or -1.
int VnymrAngleOutOfRange(const double* deg) {
  for (int i = 0; i < 3; ++i) {
    if (std::fabs(deg[i]) > (i == 1 ? 90.0 : 360.0)) return i;
  }
  return -1;
}

// The sample of a $VNYMR's twelve numbers, in the sentence's order and units.
ImuSample VnymrSample(const double* v) {
  ImuSample s;
  s.yaw_rad = v[0] * kDegToRad;
  s.pitch_rad = v[1] * kDegToRad;
  s.roll_rad = v[2] * kDegToRad;
  s.mag_gauss = Eigen::Vector3d(v[3], v[4], v[5]);
  s.accel_m_s2 = Eigen::Vector3d(v[6], v[7], v[8]);
  s.gyro_rad_s = Eigen::Vector3d(v[9], v[10], v[11]);
  return s;
}

SentenceResult ParseVnymr(const Fields& f) {
  if (f.size() != 13) {
    return Fail("VNYMR with " + std::to_string(f.size() - 1) + " fields (12 expected)");
  }
  double v[12];
  for (int i = 0; i < 12; ++i) {
    if (!ParseNumber(f[i + 1], &v[i]))
      return Fail("VNYMR field " + std::to_string(i + 1) + " not a number");
    if (!std::isfinite(v[i])) return Fail("VNYMR field " + std::to_string(i + 1) + " empty");
  }
  static constexpr const char* kAngle[3] = {"yaw", "pitch", "roll"};
  if (const int i = VnymrAngleOutOfRange(v); i >= 0) {
    return Fail(std::string("VNYMR ") + kAngle[i] + " " + std::string(f[i + 1]) +
                " deg out of range (+-" + (i == 1 ? "90" : "360") + ")");
  }
  VnymrSentence s;
  s.sample = VnymrSample(v);
  SentenceResult r;
  r.sentence = s;
  return r;
}

SentenceResult ParseGga(std::string_view talker, const Fields& f) {
  // $xxGGA,time,lat,N,lon,W,quality,sats,hdop,alt,M,geoid,M,age,station
  if (f.size() < 10)
    return Fail("GGA with " + std::to_string(f.size() - 1) + " fields (14 expected)");
  GgaSentence g;
  g.talker = std::string(talker);
  if (!ParseTimeOfDay(f[1], &g.time_of_day_s)) return Fail("GGA time not hhmmss.ss");
  double q;
  if (!ParseNumber(f[6], &q)) return Fail("GGA fix quality not a number");
  // Range-checked as a double: casting a huge value to int is undefined.
  if (std::isfinite(q) && (q < 0 || q > 8)) return Fail("GGA fix quality out of range");
  g.fix_quality = std::isfinite(q) ? static_cast<int>(q) : 0;
  double sats, hdop, alt;
  if (!ParseNumber(f[7], &sats)) return Fail("GGA satellites not a number");
  if (!ParseNumber(f[8], &hdop)) return Fail("GGA HDOP not a number");
  if (!ParseNumber(f[9], &alt)) return Fail("GGA altitude not a number");
  if (std::isfinite(sats) && (sats < 0 || sats > 999)) return Fail("GGA satellites out of range");
  g.satellites = std::isfinite(sats) ? static_cast<int>(sats) : -1;
  g.hdop = hdop;
  g.alt_m = alt;
  if (g.fix_quality != 0) {
    if (!ParseLatLon(f[2], f[3], true, &g.lat_deg)) return Fail("GGA latitude malformed");
    if (!ParseLatLon(f[4], f[5], false, &g.lon_deg)) return Fail("GGA longitude malformed");
    if (!std::isfinite(g.lat_deg) || !std::isfinite(g.lon_deg))
      return Fail("GGA with a fix quality but no position");
    if (!std::isfinite(g.time_of_day_s)) return Fail("GGA with a position but no time");
  }
  SentenceResult r;
  r.sentence = g;
  return r;
}

SentenceResult ParseRmc(std::string_view talker, const Fields& f) {
  // $xxRMC,time,status,lat,N,lon,W,speed_kn,course,ddmmyy,magvar,E[,mode]
  if (f.size() < 10)
    return Fail("RMC with " + std::to_string(f.size() - 1) + " fields (11+ expected)");
  RmcSentence m;
  m.talker = std::string(talker);
  if (!ParseTimeOfDay(f[1], &m.time_of_day_s)) return Fail("RMC time not hhmmss.ss");
  m.valid = (f[2] == "A");
  if (!m.valid && f[2] != "V") return Fail("RMC status neither A nor V");
  if (m.valid) {
    if (!ParseLatLon(f[3], f[4], true, &m.lat_deg)) return Fail("RMC latitude malformed");
    if (!ParseLatLon(f[5], f[6], false, &m.lon_deg)) return Fail("RMC longitude malformed");
  }
  double kn, course;
  if (!ParseNumber(f[7], &kn)) return Fail("RMC speed not a number");
  if (!ParseNumber(f[8], &course)) return Fail("RMC course not a number");
  m.speed_m_s = kn * kKnotsToMs;
  m.course_deg = course;
  std::string_view date = f[9];
  if (date.size() == 6) {
    for (char c : date) {
      if (!std::isdigit(static_cast<unsigned char>(c))) return Fail("RMC date not ddmmyy");
    }
    m.day = (date[0] - '0') * 10 + (date[1] - '0');
    m.month = (date[2] - '0') * 10 + (date[3] - '0');
    int yy = (date[4] - '0') * 10 + (date[5] - '0');
    m.year = yy < 80 ? 2000 + yy : 1900 + yy;
    if (m.day < 1 || m.day > 31 || m.month < 1 || m.month > 12)
      return Fail("RMC date out of range");
  } else if (!date.empty()) {
    return Fail("RMC date not ddmmyy");
  }
  SentenceResult r;
  r.sentence = m;
  return r;
}

SentenceResult ParseVtg(std::string_view talker, const Fields& f) {
  // $xxVTG,course,T,course_m,M,speed_kn,N,speed_kmh,K[,mode]   (old form: $xxVTG,c,cm,kn,kmh)
  VtgSentence v;
  v.talker = std::string(talker);
  double course = kNaN, kn = kNaN, kmh = kNaN;
  if (f.size() >= 9) {
    if (!ParseNumber(f[1], &course)) return Fail("VTG course not a number");
    if (!ParseNumber(f[5], &kn)) return Fail("VTG speed not a number");
    if (!ParseNumber(f[7], &kmh)) return Fail("VTG speed not a number");
  } else if (f.size() == 5) {
    if (!ParseNumber(f[1], &course) || !ParseNumber(f[3], &kn) || !ParseNumber(f[4], &kmh))
      return Fail("VTG field not a number");
  } else {
    return Fail("VTG with " + std::to_string(f.size() - 1) + " fields");
  }
  v.course_deg = course;
  v.speed_m_s = std::isfinite(kmh) ? kmh * kKmhToMs : kn * kKnotsToMs;
  SentenceResult r;
  r.sentence = v;
  return r;
}

std::string Hex2(unsigned v) {
  static constexpr char kDigits[] = "0123456789ABCDEF";
  return {kDigits[(v >> 4) & 0xF], kDigits[v & 0xF]};
}

// Appends printf's "%+0<width>.<precision>f" of v: sign always, zeros after it up to the width.
// RoundToDecimals and to_chars give printf's digits (all three round the exact binary value,
// ties to even).
void AppendSignedFixed(double v, int width, int precision, std::string* out) {
  char digits[336];  // the largest double in full, with up to 16 decimals
  uint64_t units = 0;
  if (static_cast<size_t>(width) < sizeof digits && RoundToDecimals(v, precision, &units)) {
    out->append(digits, WriteSignedFixed(units, std::signbit(v), width, precision, digits));
    return;
  }
  std::to_chars_result r{digits, std::errc::value_too_large};
  if (std::isfinite(v) && precision <= 16) {
    r = std::to_chars(digits, digits + sizeof digits, std::fabs(v), std::chars_format::fixed,
                      precision);
  }
  if (r.ec != std::errc()) {
    *out += Printf("%+0*.*f", width, precision, v);  // inf and nan are padded with blanks
    return;
  }
  const int n = static_cast<int>(r.ptr - digits);
  out->push_back(std::signbit(v) ? '-' : '+');
  if (n + 1 < width) out->append(static_cast<size_t>(width - n - 1), '0');
  out->append(digits, static_cast<size_t>(n));
}

void FormatLatLon(double deg, bool is_lat, std::string* out) {
  char hemi = is_lat ? (deg < 0 ? 'S' : 'N') : (deg < 0 ? 'W' : 'E');
  double a = std::fabs(deg);
  int d = static_cast<int>(a);
  double m = (a - d) * 60.0;
  // Rounding at 7 decimals can carry into 60.0000000.
  if (m >= 59.99999995) {
    m = 0.0;
    d += 1;
  }
  char b[32];
  std::snprintf(b, sizeof b, is_lat ? "%02d%010.7f,%c" : "%03d%010.7f,%c", d, m, hemi);
  *out += b;
}

void FormatTimeOfDay(double tod, std::string* out) {
  if (!std::isfinite(tod)) return;
  // Round to milliseconds first so that 59.9996 s does not print as 60.000.
  long long ms = std::llround(tod * 1000.0);
  ms %= 86400000LL;
  if (ms < 0) ms += 86400000LL;
  int hh = static_cast<int>(ms / 3600000);
  int mm = static_cast<int>((ms / 60000) % 60);
  double ss = (ms % 60000) / 1000.0;
  char b[24];
  std::snprintf(b, sizeof b, "%02d%02d%06.3f", hh, mm, ss);
  *out += b;
}

double TimeOfDayOf(const GpsFix& fix) {
  if (std::isfinite(fix.time_of_day_s)) return fix.time_of_day_s;
  double t = std::isfinite(fix.utc_s) ? fix.utc_s : fix.t_s;
  if (!std::isfinite(t)) return kNaN;
  double tod = std::fmod(t, 86400.0);
  return tod < 0 ? tod + 86400.0 : tod;
}

std::optional<std::string_view> ExtractSentenceView(std::string_view text) {
  size_t dollar = text.find('$');
  if (dollar == std::string_view::npos) return std::nullopt;
  std::string_view s = text.substr(dollar);
  // Python bytes repr: b'$VNYMR,...*5C\r\n' — cut at the literal "\r" / "\n" escapes or quote.
  size_t esc = s.find("\\r");
  if (esc == std::string_view::npos) esc = s.find("\\n");
  if (esc != std::string_view::npos) s = s.substr(0, esc);
  while (!s.empty() &&
         (s.back() == '\r' || s.back() == '\n' || s.back() == ' ' || s.back() == '\t' ||
          s.back() == '\'' || s.back() == '"' || s.back() == '\0')) {
    s.remove_suffix(1);
  }
  return s;
}

}  // namespace

std::string_view StripBytesRepr(std::string_view s) {
  auto is_quote = [](char c) { return c == '\'' || c == '"'; };
  auto ends_in_escape = [](std::string_view t) {
    return t.size() >= 2 && t[t.size() - 2] == '\\' && (t.back() == 'r' || t.back() == 'n');
  };
  if (s.size() >= 2 && s[0] == 'b' && is_quote(s[1])) {
    const char quote = s[1];
    s.remove_prefix(2);
    if (!s.empty() && s.back() == quote) s.remove_suffix(1);
  } else if (!s.empty() && is_quote(s.back()) && ends_in_escape(s.substr(0, s.size() - 1))) {
    s.remove_suffix(1);
  } else {
    return s;
  }
  while (ends_in_escape(s)) s.remove_suffix(2);
  return s;
}

unsigned char NmeaChecksum(std::string_view body) {
  unsigned char c = 0;
  for (char ch : body) c ^= static_cast<unsigned char>(ch);
  return c;
}

std::string WithChecksum(std::string_view dollar_body) {
  std::string_view body = dollar_body;
  if (!body.empty() && body.front() == '$') body.remove_prefix(1);
  std::string s;
  s.reserve(body.size() + 4);
  s += '$';
  s += body;
  s += '*';
  s += Hex2(NmeaChecksum(body));
  return s;
}

std::optional<std::string> ExtractSentence(std::string_view text) {
  std::optional<std::string_view> s = ExtractSentenceView(text);
  if (!s) return std::nullopt;
  return std::string(*s);
}

SentenceResult ParseSentence(std::string_view text) {
  std::optional<std::string_view> extracted = ExtractSentenceView(text);
  if (!extracted) return Fail(text.empty() ? "empty line" : "no '$' sentence start");
  std::string_view s = *extracted;
  // A second '$' means two sentences ran together (a lost line end): reject the pair.
  if (s.find('$', 1) != std::string_view::npos) return Fail("two sentences on one line");
  for (char c : s) {
    unsigned char u = static_cast<unsigned char>(c);
    if (u < 0x20 || u > 0x7E) return Fail("non-printable byte in sentence");
  }
  size_t star = s.rfind('*');
  std::string_view body;
  if (star == std::string_view::npos) {
    return Fail("no checksum (truncated line?)");
  }
  body = s.substr(1, star - 1);
  std::string_view cs = s.substr(star + 1);
  if (cs.size() != 2) return Fail("checksum not two hex digits (truncated line?)");
  if (!(cs == "XX" || cs == "xx")) {
    int hi = HexValue(cs[0]), lo = HexValue(cs[1]);
    if (hi < 0 || lo < 0) return Fail("checksum not two hex digits");
    unsigned want = static_cast<unsigned>(hi * 16 + lo);
    unsigned got = NmeaChecksum(body);
    if (want != got)
      return Fail("checksum mismatch (" + Hex2(want) + " given, " + Hex2(got) + " computed)");
  }
  Fields f = SplitFields(body);
  std::string_view type = f[0];
  if (type.size() < 3) return Fail("sentence type '" + std::string(type) + "' too short");
  if (type == "VNYMR") return ParseVnymr(f);
  if (type.size() == 5) {
    std::string_view talker = type.substr(0, 2);
    std::string_view kind = type.substr(2);
    if (kind == "GGA") return ParseGga(talker, f);
    if (kind == "RMC") return ParseRmc(talker, f);
    if (kind == "VTG") return ParseVtg(talker, f);
  }
  for (char c : type) {
    if (!std::isalnum(static_cast<unsigned char>(c))) return Fail("malformed sentence type");
  }
  SentenceResult r;
  r.sentence = OtherSentence{std::string(type)};
  return r;
}

EncodedVnymr EncodeVnymrAndSample(const ImuSample& s) {
  constexpr double kRadToDeg = 180.0 / M_PI;
  const double v[12] = {s.yaw_rad * kRadToDeg, s.pitch_rad * kRadToDeg, s.roll_rad * kRadToDeg,
                        s.mag_gauss.x(),       s.mag_gauss.y(),         s.mag_gauss.z(),
                        s.accel_m_s2.x(),      s.accel_m_s2.y(),        s.accel_m_s2.z(),
                        s.gyro_rad_s.x(),      s.gyro_rad_s.y(),        s.gyro_rad_s.z()};
  // %+08.3f for yaw/pitch/roll, %+08.4f mag, %+07.3f accel, %+09.6f gyro.
  static constexpr int kWidth[12] = {8, 8, 8, 8, 8, 8, 7, 7, 7, 9, 9, 9};
  static constexpr int kPrecision[12] = {3, 3, 3, 4, 4, 4, 3, 3, 3, 6, 6, 6};
  EncodedVnymr e;
  uint64_t units[12];
  bool fast = true;
  for (int i = 0; i < 12 && fast; ++i) fast = RoundToDecimals(v[i], kPrecision[i], &units[i]);
  if (!fast) {  // a value too large for a count: the general formatter, and the parser after it
    std::string body = "VNYMR";
    for (int i = 0; i < 12; ++i) {
      body += ',';
      AppendSignedFixed(v[i], kWidth[i], kPrecision[i], &body);
    }
    e.text = WithChecksum(body);
    return e;
  }
  char text[12 * 19 + 16];  // "$VNYMR", 12 fields of at most 18 bytes and a ',', "*CS"
  char* end = text;
  for (char c : std::string_view("$VNYMR")) *end++ = c;
  double back[12];
  for (int i = 0; i < 12; ++i) {
    *end++ = ',';
    end = WriteSignedFixed(units[i], std::signbit(v[i]), kWidth[i], kPrecision[i], end);
    back[i] = FixedUnitsValue(units[i], kPrecision[i], std::signbit(v[i]));
  }
  const std::string checksum = Hex2(NmeaChecksum(std::string_view(text + 1, end - text - 1)));
  *end++ = '*';
  *end++ = checksum[0];
  *end++ = checksum[1];
  e.text.assign(text, end);
  if (VnymrAngleOutOfRange(back) < 0) e.sample = VnymrSample(back);
  return e;
}

std::string EncodeVnymr(const ImuSample& s) { return EncodeVnymrAndSample(s).text; }

std::string EncodeGga(const GpsFix& fix, std::string_view talker) {
  std::string s = std::string(talker) + "GGA,";
  FormatTimeOfDay(TimeOfDayOf(fix), &s);
  s += ',';
  FormatLatLon(fix.lat_deg, true, &s);
  s += ',';
  FormatLatLon(fix.lon_deg, false, &s);
  std::string sats = fix.satellites >= 0 ? std::to_string(fix.satellites) : "";
  std::string hdop = std::isfinite(fix.hdop) ? Printf("%.2f", fix.hdop) : "";
  std::string alt = std::isfinite(fix.alt_m) ? Printf("%.3f", fix.alt_m) : "";
  s += Printf(",%d,%s,%s,%s,M,,M,,", fix.fix_quality, sats.c_str(), hdop.c_str(), alt.c_str());
  return WithChecksum(s);
}

std::string EncodeRmc(const GpsFix& fix, std::string_view talker) {
  std::string s = std::string(talker) + "RMC,";
  FormatTimeOfDay(TimeOfDayOf(fix), &s);
  s += ",A,";
  FormatLatLon(fix.lat_deg, true, &s);
  s += ',';
  FormatLatLon(fix.lon_deg, false, &s);
  std::string speed =
      std::isfinite(fix.speed_m_s) ? Printf("%.3f", fix.speed_m_s / kKnotsToMs) : "";
  std::string course = std::isfinite(fix.course_deg) ? Printf("%.2f", fix.course_deg) : "";
  std::string date;
  double t = std::isfinite(fix.utc_s) ? fix.utc_s : fix.t_s;
  if (std::isfinite(t)) {
    std::time_t tt = static_cast<std::time_t>(std::floor(t));
    std::tm tm{};
    gmtime_r(&tt, &tm);
    date = Printf("%02d%02d%02d", tm.tm_mday, tm.tm_mon + 1, tm.tm_year % 100);
  }
  s += "," + speed + "," + course + "," + date + ",,,A";
  return WithChecksum(s);
}

}  // namespace navfuse
