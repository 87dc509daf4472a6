#include "drivers/vn100_driver.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "drivers/sentences.h"

namespace navfuse {
namespace {

constexpr int kVnAsyncRates[] = {1, 2, 4, 5, 10, 20, 25, 40, 50, 100, 200};
constexpr int kVnBauds[] = {9600, 19200, 38400, 57600, 115200, 128000, 230400, 460800, 921600};
// A $VNYMR line is about 120 bytes; at 10 bits per byte (8N1) that sets the least baud per rate.
constexpr int kVnymrBytes = 122;

std::string Framed(std::string_view body) {
  char cs[4];
  std::snprintf(cs, sizeof cs, "%02X", NmeaChecksum(body));
  return "$" + std::string(body) + "*" + cs;
}

std::vector<std::string> SplitCommas(std::string_view s) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    size_t comma = s.find(',', start);
    out.emplace_back(s.substr(start, comma == std::string_view::npos ? s.npos : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

bool ParseInt(const std::string& s, int* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  long x = std::strtol(s.c_str(), &end, 10);
  if (*end != '\0') return false;
  *v = static_cast<int>(x);
  return true;
}

// Body between '$' and '*' of the sentence in `line`, and whether its checksum is good
// (absent or "XX" counts as good, as the sensor allows).
bool SplitSentence(std::string_view line, std::string_view* body, bool* checksum_ok) {
  size_t dollar = line.find('$');
  if (dollar == std::string_view::npos) return false;
  std::string_view rest = line.substr(dollar + 1);
  while (!rest.empty() && (rest.back() == '\r' || rest.back() == '\n' || rest.back() == ' '))
    rest.remove_suffix(1);
  size_t star = rest.find('*');
  *body = rest.substr(0, star);
  *checksum_ok = true;
  if (star != std::string_view::npos) {
    std::string_view cs = rest.substr(star + 1);
    if (cs == "XX" || cs == "xx") return true;
    if (cs.size() != 2 || !std::isxdigit(static_cast<unsigned char>(cs[0])) ||
        !std::isxdigit(static_cast<unsigned char>(cs[1]))) {
      *checksum_ok = false;
      return true;
    }
    *checksum_ok = std::strtol(std::string(cs).c_str(), nullptr, 16) == NmeaChecksum(*body);
  }
  return true;
}

// The sensor echoes numbers in its own format ("+1.040000" for "1.04", fewer decimals than
// sent): equal when they agree to the echo's last printed digit.
bool SameValue(const std::string& echo, const std::string& sent) {
  if (echo == sent) return true;
  char* ea = nullptr;
  char* eb = nullptr;
  double x = std::strtod(echo.c_str(), &ea);
  double y = std::strtod(sent.c_str(), &eb);
  if (echo.empty() || sent.empty() || *ea != '\0' || *eb != '\0') return false;
  const size_t dot = echo.find('.');
  const size_t e = echo.find_first_of("eE");
  if (dot == std::string::npos || e != std::string::npos) return x == y;
  const int decimals = static_cast<int>(echo.size() - dot - 1);
  return std::abs(x - y) <= 0.5 * std::pow(10.0, -decimals) * (1 + 1e-9) + 1e-15 * std::abs(y);
}

std::string FormatVnFloat(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.6f", v);
  return buf;
}

std::string RegisterName(int reg) {
  char buf[48];
  const char* what = reg == kVnRegisterBaud              ? " (serial baud rate)"
                     : reg == kVnRegisterAsyncType       ? " (async data output type)"
                     : reg == kVnRegisterAsyncRate       ? " (async data output frequency)"
                     : reg == kVnRegisterMagCompensation ? " (magnetometer compensation)"
                                                         : "";
  std::snprintf(buf, sizeof buf, "register %d%s", reg, what);
  return buf;
}

}  // namespace

const char* VnErrorName(int code) {
  switch (code) {
    case 1:
      return "hard fault";
    case 2:
      return "serial buffer overflow";
    case 3:
      return "invalid checksum";
    case 4:
      return "invalid command";
    case 5:
      return "not enough parameters";
    case 6:
      return "too many parameters";
    case 7:
      return "invalid parameter";
    case 8:
      return "invalid register";
    case 9:
      return "unauthorized access";
    case 10:
      return "watchdog reset";
    case 11:
      return "output buffer overflow";
    case 12:
      return "insufficient baud rate";
    case 255:
      return "error buffer overflow";
    default:
      return "unknown error";
  }
}

std::string VnWriteRegisterCommand(int reg, std::string_view values) {
  char head[16];
  std::snprintf(head, sizeof head, "VNWRG,%02d,", reg);
  return Framed(std::string(head) + std::string(values));
}

std::string VnReadRegisterCommand(int reg) {
  char body[16];
  std::snprintf(body, sizeof body, "VNRRG,%02d", reg);
  return Framed(body);
}

int ParseVnError(std::string_view line) {
  size_t at = line.find("$VNERR,");
  if (at == std::string_view::npos) return -1;
  std::string_view rest = line.substr(at + 7);
  std::string code(rest.substr(0, rest.find('*')));
  if (code.empty() || code.size() > 3) return -1;
  for (char c : code)
    if (!std::isxdigit(static_cast<unsigned char>(c))) return -1;
  int hex = static_cast<int>(std::strtol(code.c_str(), nullptr, 16));
  // Hex is what the SDK reads; 0x10-0x12 are no codes, so "10"-"12" there mean decimal 10-12.
  if (hex >= 0x10 && hex <= 0x12) return hex - 6;
  return hex;
}

bool IsVnAsyncRate(int hz) {
  for (int r : kVnAsyncRates)
    if (r == hz) return true;
  return false;
}

bool IsVnBaud(int baud) {
  for (int b : kVnBauds)
    if (b == baud) return true;
  return false;
}

Status Vn100Driver::Transact(const std::string& command, const std::string& answer_prefix,
                             double timeout_s, int attempts, std::string* answer,
                             std::vector<ReceivedLine>* received) {
  std::string last_problem = "no answer within " + std::to_string(timeout_s) + " s";
  for (int attempt = 0; attempt < std::max(1, attempts); ++attempt) {
    Status st = port_->Write(command + "\r\n");
    if (!st.ok()) return st;
    const int64_t deadline = RealtimeNowNs() + static_cast<int64_t>(timeout_s * 1e9);
    bool retry = false;
    while (!retry) {
      const int64_t left_ns = deadline - RealtimeNowNs();
      if (left_ns <= 0) break;
      std::vector<ReceivedLine> lines;
      std::string error;
      ReadOutcome r = reader_.ReadLines(left_ns * 1e-9, &lines, &error);
      if (r == ReadOutcome::kClosed) return Status::Error(error);
      for (size_t i = 0; i < lines.size(); ++i) {
        const std::string& text = lines[i].text;
        if (received) received->push_back(lines[i]);
        if (!answer->empty() || retry) continue;  // keep collecting the rest of the chunk
        size_t dollar = text.find('$');
        std::string_view sentence = dollar == std::string::npos
                                        ? std::string_view()
                                        : std::string_view(text).substr(dollar);
        if (sentence.rfind("$VNERR,", 0) == 0) {
          int code = ParseVnError(sentence);
          last_problem =
              "sensor answered $VNERR " + std::to_string(code) + " (" + VnErrorName(code) + ")";
          // A checksum error is line noise: worth another attempt; anything else is final.
          if (code == static_cast<int>(VnError::kInvalidChecksum)) {
            retry = true;
            continue;
          }
          return Status::Error(last_problem);
        }
        if (sentence.rfind(answer_prefix, 0) == 0) {
          std::string_view body;
          bool ok = false;
          SplitSentence(sentence, &body, &ok);
          if (!ok) {
            last_problem = "answer with a bad checksum: " + std::string(sentence);
            retry = true;
            continue;
          }
          *answer = std::string(body);
        }
      }
      if (!answer->empty()) return Status::Ok();
    }
  }
  return Status::Error(last_problem);
}

Status Vn100Driver::WriteRegister(int reg, std::string_view values,
                                  std::vector<ReceivedLine>* received) {
  const std::string command = VnWriteRegisterCommand(reg, values);
  char prefix[16];
  std::snprintf(prefix, sizeof prefix, "$VNWRG,%02d", reg);
  std::string answer;
  Status st = Transact(command, prefix, reply_timeout_s_, attempts_, &answer, received);
  const std::string what = "VN-100 on " + port_->path() + ": writing " + RegisterName(reg) + " = " +
                           std::string(values) + ": ";
  if (!st.ok()) return Status::Error(what + st.message());
  // The echo is the register as the sensor now holds it: it must say what we wrote.
  std::vector<std::string> got = SplitCommas(answer);
  std::vector<std::string> want = SplitCommas(values);
  // got[0] is "VNWRG", got[1] the register; values start at got[2].
  bool same = got.size() == want.size() + 2;
  for (size_t i = 0; same && i < want.size(); ++i) same = SameValue(got[i + 2], want[i]);
  if (!same) return Status::Error(what + "echo differs: $" + answer);
  return Status::Ok();
}

Status Vn100Driver::ReadRegister(int reg, std::string* values,
                                 std::vector<ReceivedLine>* received) {
  char prefix[16];
  std::snprintf(prefix, sizeof prefix, "$VNRRG,%02d", reg);
  std::string answer;
  Status st =
      Transact(VnReadRegisterCommand(reg), prefix, reply_timeout_s_, attempts_, &answer, received);
  if (!st.ok())
    return Status::Error("VN-100 on " + port_->path() + ": reading " + RegisterName(reg) + ": " +
                         st.message());
  // "VNRRG,06,14" -> "14"
  size_t first = answer.find(',');
  size_t second = first == std::string::npos ? first : answer.find(',', first + 1);
  *values = second == std::string::npos ? std::string() : answer.substr(second + 1);
  return Status::Ok();
}

Status Vn100Driver::SwitchBaud(int baud, std::vector<ReceivedLine>* received) {
  if (!IsSupportedBaud(baud))
    return Status::Error("VN-100 on " + port_->path() + ": baud " + std::to_string(baud) +
                         " is not supported by this host");
  Status st = WriteRegister(kVnRegisterBaud, std::to_string(baud), received);
  if (!st.ok()) return st;
  st = port_->SetBaud(baud);
  if (!st.ok()) return st;
  // Bytes that straddled the switch are garbage at either baud.
  port_->DiscardInput();
  reader_.Reset();
  std::string value;
  st = ReadRegister(kVnRegisterBaud, &value, received);
  if (!st.ok())
    return Status::Error(st.message() + " (after switching to " + std::to_string(baud) + " baud)");
  return Status::Ok();
}

Status Vn100Driver::Configure(const Vn100Config& config, std::vector<ReceivedLine>* received) {
  reply_timeout_s_ = config.reply_timeout_s;
  attempts_ = config.attempts;
  const bool change_baud = config.baud > 0 && config.baud != port_->baud();
  // The sensor refuses an output that does not fit the baud: a faster baud goes before a higher
  // rate, a slower one after a lower rate.
  const bool baud_first = change_baud && config.baud > port_->baud();
  if (baud_first) {
    Status st = SwitchBaud(config.baud, received);
    if (!st.ok()) return st;
  }
  if (config.async_type > 0) {
    Status st = WriteRegister(kVnRegisterAsyncType, std::to_string(config.async_type), received);
    if (!st.ok()) return st;
  }
  if (config.rate_hz > 0) {
    Status st = WriteRegister(kVnRegisterAsyncRate, std::to_string(config.rate_hz), received);
    if (!st.ok()) return st;
  }
  if (change_baud && !baud_first) return SwitchBaud(config.baud, received);
  return Status::Ok();
}

Status Vn100Driver::WriteSettings(std::vector<ReceivedLine>* received) {
  std::string answer;
  Status st = Transact(Framed("VNWNV"), "$VNWNV", std::max(reply_timeout_s_, 2.0), attempts_,
                       &answer, received);
  if (!st.ok())
    return Status::Error("VN-100 on " + port_->path() +
                         ": write settings ($VNWNV): " + st.message());
  return Status::Ok();
}

Status Vn100Driver::RunScript(const std::vector<std::string>& commands,
                              std::vector<std::string>* done, std::vector<ReceivedLine>* received) {
  struct Step {
    std::string kind;  // "VNWRG" or "VNWNV"
    int reg = 0;
    std::string values;
  };
  std::vector<Step> steps;
  for (size_t i = 0; i < commands.size(); ++i) {
    std::string_view body;
    bool ok = false;
    const std::string where = "command " + std::to_string(i + 1) + " (" + commands[i] + "): ";
    if (!SplitSentence(commands[i], &body, &ok)) return Status::Error(where + "not a sentence");
    if (commands[i].find('*') == std::string::npos || !ok)
      return Status::Error(where + "missing or wrong checksum");
    std::vector<std::string> f = SplitCommas(body);
    Step step;
    step.kind = f[0];
    if (step.kind == "VNWRG") {
      if (f.size() < 3 || !ParseInt(f[1], &step.reg))
        return Status::Error(where + "expected $VNWRG,REG,VALUES");
      std::string_view b = body;
      step.values = std::string(b.substr(b.find(',', 6) + 1));
    } else if (step.kind != "VNWNV") {
      return Status::Error(where + "only register writes and $VNWNV are sent");
    }
    steps.push_back(step);
  }
  for (const Step& s : steps) {
    Status st =
        s.kind == "VNWNV" ? WriteSettings(received) : WriteRegister(s.reg, s.values, received);
    if (!st.ok()) return st;
    if (done)
      done->push_back(s.kind == "VNWNV" ? Framed("VNWNV")
                                        : VnWriteRegisterCommand(s.reg, s.values));
  }
  return Status::Ok();
}

std::string Vn100Emulator::Error(VnError e) {
  ++errors_;
  char body[16];
  std::snprintf(body, sizeof body, "VNERR,%02X", static_cast<int>(e));
  return Framed(body);
}

std::string Vn100Emulator::Answer(std::string_view line) {
  std::string_view body;
  bool checksum_ok = false;
  if (!SplitSentence(line, &body, &checksum_ok)) return "";
  ++commands_;
  if (!checksum_ok) return Error(VnError::kInvalidChecksum);
  std::vector<std::string> f = SplitCommas(body);
  const std::string& cmd = f[0];
  if (cmd == "VNWNV" || cmd == "VNRFS" || cmd == "VNRST") {
    if (f.size() > 1) return Error(VnError::kTooManyParameters);
    if (cmd == "VNWNV") ++settings_writes_;
    return Framed(cmd);
  }
  if (cmd != "VNWRG" && cmd != "VNRRG") return Error(VnError::kInvalidCommand);
  if (f.size() < 2 || f[1].empty()) return Error(VnError::kNotEnoughParameters);
  int reg = 0;
  if (!ParseInt(f[1], &reg)) return Error(VnError::kInvalidParameter);
  char head[16];
  std::snprintf(head, sizeof head, "%s,%02d,", cmd.c_str(), reg);
  if (cmd == "VNRRG") {
    if (f.size() > 2) return Error(VnError::kTooManyParameters);
    switch (reg) {
      case kVnRegisterModel:
        return Framed(std::string(head) + "VN-100T-CR");
      case 2:
        return Framed(std::string(head) + "2");
      case kVnRegisterSerialNumber:
        return Framed(std::string(head) + "0100012345");
      case kVnRegisterFirmware:
        return Framed(std::string(head) + "2.1.0.0");
      case kVnRegisterBaud:
        return Framed(std::string(head) + std::to_string(baud_));
      case kVnRegisterAsyncType:
        return Framed(std::string(head) + std::to_string(async_type_));
      case kVnRegisterAsyncRate:
        return Framed(std::string(head) + std::to_string(rate_hz_));
      case kVnRegisterMagCompensation: {
        std::string v;
        for (double x : mag_compensation_) v += (v.empty() ? "" : ",") + FormatVnFloat(x);
        return Framed(std::string(head) + v);
      }
      default:
        return Error(VnError::kInvalidRegister);
    }
  }
  if (reg >= 1 && reg <= 4) return Error(VnError::kUnauthorizedAccess);
  if (reg == kVnRegisterMagCompensation) {
    if (f.size() < 2 + mag_compensation_.size()) return Error(VnError::kNotEnoughParameters);
    if (f.size() > 2 + mag_compensation_.size()) return Error(VnError::kTooManyParameters);
    std::vector<double> v;
    for (size_t i = 2; i < f.size(); ++i) {
      char* end = nullptr;
      const double x = std::strtod(f[i].c_str(), &end);
      if (f[i].empty() || *end != '\0' || !std::isfinite(x))
        return Error(VnError::kInvalidParameter);
      v.push_back(x);
    }
    mag_compensation_ = v;
    std::string echo;
    for (double x : v) echo += (echo.empty() ? "" : ",") + FormatVnFloat(x);
    return Framed(std::string(head) + echo);
  }
  if (reg != kVnRegisterBaud && reg != kVnRegisterAsyncType && reg != kVnRegisterAsyncRate)
    return Error(VnError::kInvalidRegister);
  if (f.size() < 3 || f[2].empty()) return Error(VnError::kNotEnoughParameters);
  // Register 5 takes an optional serial port number after the baud on some firmware.
  const size_t max_values = reg == kVnRegisterBaud ? 2 : 1;
  if (f.size() - 2 > max_values) return Error(VnError::kTooManyParameters);
  int value = 0;
  if (!ParseInt(f[2], &value)) return Error(VnError::kInvalidParameter);
  auto fits = [](int baud, int type, int rate) {
    return type == 0 || static_cast<long>(kVnymrBytes) * 10 * rate <= baud;
  };
  if (reg == kVnRegisterAsyncType) {
    if (value < 0 || value > 30) return Error(VnError::kInvalidParameter);
    if (!fits(baud_, value, rate_hz_)) return Error(VnError::kInsufficientBaudRate);
    async_type_ = value;
  } else if (reg == kVnRegisterAsyncRate) {
    if (!IsVnAsyncRate(value)) return Error(VnError::kInvalidParameter);
    if (!fits(baud_, async_type_, value)) return Error(VnError::kInsufficientBaudRate);
    rate_hz_ = value;
  } else {
    if (!IsVnBaud(value)) return Error(VnError::kInvalidParameter);
    if (!fits(value, async_type_, rate_hz_)) return Error(VnError::kInsufficientBaudRate);
    baud_ = value;
  }
  std::string values = std::to_string(value);
  for (size_t i = 3; i < f.size(); ++i) values += "," + f[i];
  return Framed(std::string(head) + values);
}

}  // namespace navfuse
