// VN-100 over its ASCII serial protocol: register writes and reads with real checksums, their
// answers checked, $VNERR answers reported by the manual's names; configuration at start (async
// output type VNYMR, output rate, baud). And the other side of the same protocol: an emulator
// that answers commands like the sensor does, for `navfuse replay` and for tests.
//
//   host:   $VNWRG,06,14*XX        write register 6 (async data output type) = 14 (VNYMR)
//   sensor: $VNWRG,06,14*XX        echo of the register as it now holds it
//   sensor: $VNERR,07*XX           or an error code (hex, as VectorNav's SDK reads it)
//
// Registers used: 5 serial baud rate, 6 async data output type, 7 async data output frequency,
// 23 magnetometer compensation; $VNWNV writes the settings to flash so they survive a reset.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "drivers/serial_port.h"
#include "drivers/status.h"

namespace navfuse {

// Register numbers (VN-100 user manual, system registers).
constexpr int kVnRegisterModel = 1;
constexpr int kVnRegisterSerialNumber = 3;
constexpr int kVnRegisterFirmware = 4;
constexpr int kVnRegisterBaud = 5;
constexpr int kVnRegisterAsyncType = 6;
constexpr int kVnRegisterAsyncRate = 7;
// Magnetometer compensation: C[0,0]..C[2,2] row by row, then B[0..2]; X = C (M - B).
constexpr int kVnRegisterMagCompensation = 23;
constexpr int kVnAsyncVnymr = 14;  // register 6 value for $VNYMR output

// $VNERR codes (VN-100 user manual).
enum class VnError : int {
  kHardFault = 1,
  kSerialBufferOverflow = 2,
  kInvalidChecksum = 3,
  kInvalidCommand = 4,
  kNotEnoughParameters = 5,
  kTooManyParameters = 6,
  kInvalidParameter = 7,
  kInvalidRegister = 8,
  kUnauthorizedAccess = 9,
  kWatchdogReset = 10,
  kOutputBufferOverflow = 11,
  kInsufficientBaudRate = 12,
  kErrorBufferOverflow = 255,
};
// "invalid checksum", ...; "unknown error" for codes the manual does not list.
const char* VnErrorName(int code);

// "$VNWRG,06,14*CS": register as two digits, values joined by commas.
std::string VnWriteRegisterCommand(int reg, std::string_view values);
// "$VNRRG,06*CS"
std::string VnReadRegisterCommand(int reg);
// For "$VNERR,0C*CS" (or decimal "12", as older documents write it): the code, else -1.
int ParseVnError(std::string_view line);

// The output rates (Hz) register 7 accepts and the bauds register 5 accepts.
bool IsVnAsyncRate(int hz);
bool IsVnBaud(int baud);

struct Vn100Config {
  int async_type = kVnAsyncVnymr;  // register 6; 0 leaves it alone
  int rate_hz = 40;              // register 7 (1, 2, 4, 5, 10, 20, 25, 40, 50, 100, 200); 0: leave
  int baud = 0;                  // register 5, then the port follows; 0 leaves it alone
  double reply_timeout_s = 0.5;  // per attempt, seconds
  int attempts = 2;              // a command lost in line noise is sent again
};

// Talks to a VN-100 on an open port. Every line read while waiting for an answer (async $VNYMR
// output, the answers themselves) goes to *received so that a recorder loses nothing.
class Vn100Driver {
 public:
  explicit Vn100Driver(SerialPort* port) : port_(port), reader_(port) {}

  // Writes a register and checks the echo. Errors name the register and the $VNERR by name.
  Status WriteRegister(int reg, std::string_view values, std::vector<ReceivedLine>* received);
  // Reads a register; *values is the text after the register number.
  Status ReadRegister(int reg, std::string* values, std::vector<ReceivedLine>* received);
  // Output type, rate and baud (a faster baud first, a slower one last, so that the output
  // always fits). The port switches after the baud's echo; register 5 is then read back at the
  // new baud to prove the link.
  Status Configure(const Vn100Config& config, std::vector<ReceivedLine>* received);
  // $VNWNV: keeps the current settings over a power cycle; waits for its echo.
  Status WriteSettings(std::vector<ReceivedLine>* received);
  // Sends a command script (one sentence per entry, e.g. exports' register-23 write and
  // $VNWNV): each checksum is verified before anything is sent, register writes are checked
  // against their echo, and the first refusal stops the script. *done gets the commands the
  // sensor accepted.
  Status RunScript(const std::vector<std::string>& commands, std::vector<std::string>* done,
                   std::vector<ReceivedLine>* received);

  LineReader& reader() { return reader_; }
  void set_reply_timeout_s(double s) { reply_timeout_s_ = s; }

 private:
  // Sends `command` and waits for a line starting with `answer_prefix` or a $VNERR.
  Status Transact(const std::string& command, const std::string& answer_prefix, double timeout_s,
                  int attempts, std::string* answer, std::vector<ReceivedLine>* received);
  Status SwitchBaud(int baud, std::vector<ReceivedLine>* received);
  SerialPort* port_;
  LineReader reader_;
  double reply_timeout_s_ = 0.5;
  int attempts_ = 2;
};

// Answers commands like a VN-100 does. Holds registers 1-7 and 23; checks checksums (XX
// accepted), parameter counts, values, and whether the output fits the baud; counts $VNWNV.
class Vn100Emulator {
 public:
  // The answer to one command line ("" for lines that are not commands, e.g. noise without $).
  std::string Answer(std::string_view line);

  int async_type() const { return async_type_; }
  int rate_hz() const { return rate_hz_; }
  int baud() const { return baud_; }
  void set_baud(int baud) { baud_ = baud; }
  const std::vector<double>& mag_compensation() const { return mag_compensation_; }
  int settings_writes() const { return settings_writes_; }
  int commands_answered() const { return commands_; }
  int errors_answered() const { return errors_; }

 private:
  std::string Error(VnError e);
  int async_type_ = kVnAsyncVnymr;
  int rate_hz_ = 40;
  int baud_ = 115200;
  int commands_ = 0;
  int errors_ = 0;
  int settings_writes_ = 0;
  std::vector<double> mag_compensation_ = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
};

}  // namespace navfuse
