#include "apps/commands.h"
#include "drivers/recording.h"

namespace navfuse::apps {

void AddInputOptions(CLI::App* sub, InputFlags* flags) {
  sub->add_option("RECORDING", flags->paths,
                  "recordings: drive logs, NMEA/VN-100 text, CSV, ROS 1/2 bags, .mat, or folders")
      ->required();
  sub->add_option("--columns", flags->columns,
                  "CSV columns by hand for an unknown dialect, e.g. "
                  "'t=time,gyro_x=wx,gyro_y=wy,gyro_z=wz,accel_x=ax,...'; mag_unit=tesla|gauss");
  sub->add_option("--text-imu-rate", flags->text_imu_rate_hz,
                  "VN-100 text with no timestamps: the output rate to assume (Hz)")
      ->capture_default_str();
  sub->add_option("--date", flags->date,
                  "NMEA text with no date and no timestamps: the UTC date YYYY-MM-DD");
}

Drive ReadInputs(const InputFlags& flags) {
  ReadOptions options;
  options.text_imu_rate_hz = flags.text_imu_rate_hz;
  options.date = flags.date;
  if (!flags.columns.empty()) {
    std::string err = ParseColumnMap(flags.columns, &options.columns);
    if (!err.empty()) throw CommandError{"--columns: " + err, 2};
  }
  Drive drive;
  Status st = ReadRecordings(flags.paths, options, &drive);
  if (!st.ok()) throw CommandError{st.message(), 1};
  return drive;
}

void AddNotBuiltCommand(CLI::App& app, const std::string& name, const std::string& what) {
  CLI::App* sub = app.add_subcommand(name, what + " (not built yet)");
  sub->allow_extras();
  sub->callback([name]() {
    throw CommandError{name + " is not built yet in this version of navfuse", 2};
  });
}

}  // namespace navfuse::apps
