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
  sub->add_flag("--force", flags->force,
                "send the calibration even when its verdict is poor (refused without)");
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

// The commands to send and the verdict the file states ("" where it states none).
struct FileToSend {
  std::vector<std::string> commands;
  std::string grade, summary;
};

// calibration.json/.yaml "verdict"; a summary.json's "calibration_verdict" only when calibrate
// wrote it (smooth and compare hold the smoother's calibration, not the graded circles').
void VerdictOfJson(const nlohmann::json& j, FileToSend* out) {
  nlohmann::json v;
  if (j.contains("verdict")) {
    v = j["verdict"];
  } else if (j.value("command", "") == "calibrate" && j.contains("calibration_verdict")) {
    v = j["calibration_verdict"];
  }
  if (!v.is_object() || !v.contains("grade") || !v["grade"].is_string()) return;
  out->grade = v["grade"].get<std::string>();
  if (v.contains("summary") && v["summary"].is_string())
    out->summary = v["summary"].get<std::string>();
}

std::string Slurp(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw CommandError{path + ": cannot read", 1};
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

FileToSend ReadFileToSend(const std::string& path) {
  FileToSend out;
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".json" || ext == ".yaml" || ext == ".yml") {
    CalibrationFile file;
    Status st = ReadCalibrationFile(path, &file);
    if (!st.ok()) throw CommandError{st.message(), 1};
    out.commands = Vn100MagCompensationCommands(file.calibration);
    nlohmann::json j;
    if (ext == ".json") {
      j = nlohmann::json::parse(Slurp(path), nullptr, false);
    } else if (!YamlToJson(Slurp(path), &j).ok()) {
      j = nullptr;
    }
    if (j.is_object()) VerdictOfJson(j, &out);
    return out;
  }
  const std::string text = Slurp(path);
  Eigen::Matrix3d c;
  Eigen::Vector3d b;
  bool has_wnv = false;
  Status st = ParseVn100CommandScript(text, &c, &b, &has_wnv);
  if (!st.ok()) throw CommandError{path + ": " + st.message(), 1};
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (line.rfind("$VN", 0) == 0) out.commands.push_back(line);
    const std::string grade = GradeOfVerdictComment(line);
    if (!grade.empty()) {
      out.grade = grade;
      out.summary = line.substr(line.find(grade));
    }
  }
  return out;
}

}  // namespace

void SendCalibrationFile(const std::string& path, const Vn100SendFlags& flags) {
  const FileToSend file = ReadFileToSend(path);
  if (file.grade == "poor" && !flags.force) {
    throw CommandError{path + ": the calibration's verdict is " + file.summary +
                           "; not sent: calibrate again, or add --force to send it anyway",
                       1};
  }
  SendToVn100(file.commands, flags);
}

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
  sub->callback([args]() { SendCalibrationFile(args->file, args->send); });
}

}  // namespace navfuse::apps
