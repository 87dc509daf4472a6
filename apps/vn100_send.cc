// navfuse send-calibration CALIBRATION --imu DEV: writes a calibration (calibration.json/.yaml,
// a summary.json, or the exported VN-100 command script) into the sensor's register 23 and keeps
// it with $VNWNV.
#include "apps/vn100_send.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "apps/commands.h"
#include "drivers/serial_port.h"
#include "drivers/vn100_driver.h"
#include "estimator/outputs/exports.h"

namespace navfuse::apps {

void AddVn100SendOptions(CLI::App* sub, Vn100SendFlags* flags) {
  sub->add_option("--baud", flags->baud, "the sensor's baud rate")->capture_default_str();
  sub->add_flag("--no-save", flags->no_save,
                "do not send $VNWNV: the calibration then lasts until the sensor is reset");
  sub->add_option("--reply-timeout", flags->reply_timeout_s, "wait per answer (s)")
      ->capture_default_str();
}

void SendToVn100(const std::vector<std::string>& commands, const Vn100SendFlags& flags) {
  std::vector<std::string> script;
  for (const std::string& c : commands)
    if (!(flags.no_save && c.rfind("$VNWNV", 0) == 0)) script.push_back(c);
  SerialPort port;
  SerialOptions options;
  options.baud = flags.baud;
  Status st = port.Open(flags.device, options);
  if (!st.ok()) throw CommandError{st.message(), 1};
  Vn100Driver driver(&port);
  driver.set_reply_timeout_s(flags.reply_timeout_s);
  std::vector<std::string> done;
  st = driver.RunScript(script, &done, nullptr);
  for (const std::string& c : done) std::printf("sent and confirmed: %s\n", c.c_str());
  if (!st.ok()) throw CommandError{st.message(), 1};
  std::printf(
      "%s: magnetometer compensation written%s\n", flags.device.c_str(),
      flags.no_save ? " (not saved: lasts until the next reset)" : " and saved to flash ($VNWNV)");
}

namespace {

std::vector<std::string> CommandsFromFile(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".json" || ext == ".yaml" || ext == ".yml") {
    CalibrationFile file;
    Status st = ReadCalibrationFile(path, &file);
    if (!st.ok()) throw CommandError{st.message(), 1};
    return Vn100MagCompensationCommands(file.calibration);
  }
  std::ifstream f(path);
  if (!f) throw CommandError{path + ": cannot read", 1};
  std::stringstream ss;
  ss << f.rdbuf();
  Eigen::Matrix3d c;
  Eigen::Vector3d b;
  bool has_wnv = false;
  Status st = ParseVn100CommandScript(ss.str(), &c, &b, &has_wnv);
  if (!st.ok()) throw CommandError{path + ": " + st.message(), 1};
  std::vector<std::string> commands;
  std::istringstream lines(ss.str());
  std::string line;
  while (std::getline(lines, line)) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (line.rfind("$VN", 0) == 0) commands.push_back(line);
  }
  return commands;
}

}  // namespace

void AddSendCalibrationCommand(CLI::App& app) {
  struct Args {
    std::string file;
    Vn100SendFlags send;
  };
  auto args = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(
      "send-calibration",
      "write a magnetometer calibration into a connected VN-100 (register 23, then $VNWNV)");
  sub->add_option("CALIBRATION", args->file,
                  "calibration.json/.yaml or summary.json, or vn100_mag_compensation.txt")
      ->required();
  sub->add_option("--imu", args->send.device, "serial port of the VN-100")->required();
  AddVn100SendOptions(sub, &args->send);
  sub->callback([args]() { SendToVn100(CommandsFromFile(args->file), args->send); });
}

}  // namespace navfuse::apps
