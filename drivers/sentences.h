// Parsing and writing of the ASCII sentences the devices emit: VN-100 $VNYMR and NMEA 0183
// GGA, RMC, VTG from any talker (GP, GN, GL, GA, BD, ...).
//
// Accepted around a sentence: leading garbage before '$', trailing CR/LF and whitespace, and the
// Python bytes form b'$VNYMR,...*CS\r\n' (with literal backslash escapes) that bag exports hold.
// The checksum (two hex digits, XOR of the bytes between '$' and '*') is checked; "XX" means
// unchecked, as the VN-100 allows.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "drivers/samples.h"

namespace navfuse {

// XOR of the bytes of `body` (the text between '$' and '*').
unsigned char NmeaChecksum(std::string_view body);

// Appends "*CS" to "$BODY" (body without '$'), giving a complete sentence without CR/LF.
std::string WithChecksum(std::string_view dollar_body);

// text without the Python bytes form around it: b'$VNYMR,...*CS\r\n' (or the part a reader
// left of it, $VNYMR,...*CS\r\n') -> $VNYMR,...*CS; any other text as it is.
std::string_view StripBytesRepr(std::string_view text);

// The sentence stripped of its wrapping (bytes form, garbage, CR/LF): "$....*CS", or nullopt
// if there is no '$' in the text.
std::optional<std::string> ExtractSentence(std::string_view text);

// A $VNYMR record; time is not part of the sentence.
struct VnymrSentence {
  ImuSample sample;  // t_s left NaN
};

// GGA. A fix quality of 0 parses fine (no_fix() true) and must not be used as a position.
struct GgaSentence {
  std::string talker;  // "GP", "GN", ...
  double time_of_day_s = kNaN;
  double lat_deg = kNaN;
  double lon_deg = kNaN;
  int fix_quality = 0;
  int satellites = -1;
  double hdop = kNaN;
  double alt_m = kNaN;
  bool no_fix() const { return fix_quality == 0 || !std::isfinite(lat_deg); }
};

// RMC: status A (valid) / V (void), speed and course, date.
struct RmcSentence {
  std::string talker;
  double time_of_day_s = kNaN;
  bool valid = false;
  double lat_deg = kNaN;
  double lon_deg = kNaN;
  double speed_m_s = kNaN;
  double course_deg = kNaN;
  int year = 0, month = 0, day = 0;  // 0 when the date field is empty
};

// VTG: course over ground (true) and speed.
struct VtgSentence {
  std::string talker;
  double course_deg = kNaN;
  double speed_m_s = kNaN;
};

// A sentence we recognise as valid NMEA/VectorNav but do not use (GSA, GSV, VNRRG, ...).
struct OtherSentence {
  std::string type;  // "GPGSV", "VNRRG", ...
};

using Sentence = std::variant<VnymrSentence, GgaSentence, RmcSentence, VtgSentence, OtherSentence>;

struct SentenceResult {
  std::optional<Sentence> sentence;
  std::string error;  // why it was rejected, when sentence is empty
  explicit operator bool() const { return sentence.has_value(); }
};

// Parses one line of text holding one sentence (wrapping tolerated, see above).
SentenceResult ParseSentence(std::string_view text);

// Writers with valid checksums, formatted like the devices do (VN-100: yaw/pitch/roll %+08.3f,
// mag %+08.4f, accel %+07.3f, gyro %+09.6f).
std::string EncodeVnymr(const ImuSample& s);
// EncodeVnymr's text with the sample ParseSentence reads from it, taken from the rounded digits
// instead of parsing the text back. No sample where only the parser can say (a value beyond the
// fast rounding, an angle ParseSentence rejects): parse the text then. t_s is left NaN.
struct EncodedVnymr {
  std::string text;
  std::optional<ImuSample> sample;
};
EncodedVnymr EncodeVnymrAndSample(const ImuSample& s);
// GGA at the given UTC time of day; quality 1 unless the fix says otherwise. Empty fields for
// unknown satellites/HDOP/altitude. Latitude/longitude written with 7 decimals of minutes.
std::string EncodeGga(const GpsFix& fix, std::string_view talker = "GP");
// RMC with status A, speed (knots) and course; date from utc_s when finite.
std::string EncodeRmc(const GpsFix& fix, std::string_view talker = "GP");

}  // namespace navfuse
