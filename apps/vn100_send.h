// Writing a calibration into a connected VN-100: shared by `calibrate --send-to` and
// `send-calibration`.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace navfuse::apps {

struct Vn100SendFlags {
  std::string device;    // serial port of the sensor
  int baud = 115200;     // the sensor's current baud
  bool no_save = false;  // leave out $VNWNV (the values then last until the next reset)
  double reply_timeout_s = 1.0;
  bool force = false;  // send a calibration whose verdict is poor
};
// --baud, --no-save, --reply-timeout, --force (the device option is the caller's).
void AddVn100SendOptions(CLI::App* sub, Vn100SendFlags* flags);
// Sends the commands through the driver and prints what the sensor accepted; throws
// CommandError naming the port when the sensor refuses or does not answer.
void SendToVn100(const std::vector<std::string>& commands, const Vn100SendFlags& flags);
// Reads a calibration file (calibration.json/.yaml, a calibrate summary.json, or the VN-100
// script) and sends it; throws CommandError naming the file when its verdict is poor, unless
// flags.force.
void SendCalibrationFile(const std::string& path, const Vn100SendFlags& flags);

}  // namespace navfuse::apps
