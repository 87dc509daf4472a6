#include <utility>

#include "drivers/format.h"
#include "estimator/jobs/job_steps.h"
#include "estimator/screening/handedness.h"

namespace navfuse {

PreparedDrive PrepareDrive(const Drive& input, StepTimes* steps) {
  const auto start = StepTimes::Clock::now();
  PreparedDrive p;
  ScreenedDrive screened;
  if (ScreenDrive(input, ScreeningOptions(), &screened).ok()) {
    p.drive = std::move(screened.drive);
    p.flags = std::move(screened.flags);
  } else {
    p.drive = input;
  }
  p.handedness = MendGpsHandedness(&p.drive);
  if (p.handedness.mirrored)
    p.notes.push_back("GPS longitudes negated: the track mirrored the gyro's turns" +
                      Printf(" (correlation %.2f over %zu turn samples)", p.handedness.correlation,
                             p.handedness.pairs));
  steps->Add("prepare_drive", start);
  return p;
}

Calibration ZeroSigma() {
  Calibration s;
  s.soft_iron.setZero();
  s.velocity_scale = 0;
  return s;
}

BaselineCalibration ChooseCalibration(const Drive& drive, const JobRequest& request) {
  BaselineCalibration c;
  c.sigma = ZeroSigma();
  if (request.calibration) {
    c.calibration = request.calibration->calibration;
    c.sigma = request.calibration->sigma;
    c.source = request.calibration->path;
    return c;
  }
  if (CalibrateMagnetometer(drive, request.calibration_options, &c.circles).ok()) {
    c.have_circles = true;
    c.calibration = c.circles.calibration;
    c.sigma = c.circles.sigma;
    c.verdict = GradeCalibration(c.circles, request.verdict_options);
    c.source = "circles found in the drive itself";
  }
  return c;
}

std::vector<std::string> Inputs(const Drive& drive, const JobRequest& request) {
  return drive.sources.empty() ? request.inputs : drive.sources;
}

}  // namespace navfuse
