// What a job needs from the recording, checked before anything runs: calibrate the VN-100's
// samples, the other jobs both the IMU and GPS fixes (without either they would print NaN).
#include "drivers/format.h"
#include "estimator/jobs/job_steps.h"

namespace navfuse {

Status CheckJobInputs(const Drive& drive, const std::string& command) {
  size_t fixes = 0;
  for (const GpsFix& f : drive.gps) fixes += std::isfinite(f.lat_deg) && std::isfinite(f.lon_deg);
  const bool needs_gps = command != "calibrate";
  if (drive.imu.empty()) {
    const std::string needs =
        needs_gps ? " needs both IMU and GPS" : " needs the VN-100's IMU and magnetometer samples";
    return Status::Error(Printf("no IMU data (%zu GPS fixes); ", fixes) + command + needs +
                         ": give the IMU recording too");
  }
  if (needs_gps && fixes == 0) {
    const std::string no_fix = drive.no_fix_count > 0
                                   ? Printf("%zu GPS sentences without a fix, ", drive.no_fix_count)
                                   : "";
    return Status::Error("no GPS fixes (" + no_fix +
                         Printf("%zu IMU samples); ", drive.imu.size()) + command +
                         " needs both IMU and GPS: give the GPS recording too (calibrate works "
                         "on the IMU alone)");
  }
  return Status::Ok();
}

}  // namespace navfuse
