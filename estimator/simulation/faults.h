// Fault injectors for simulated drives (issue 8): the defects real sensors and loggers produce,
// applied to a clean Drive so that tests can hold each estimator's behaviour against them.
//
// Two kinds:
// - Sample faults change Drive::imu / Drive::gps (what the estimators read) and leave
//   Drive::lines alone; ReencodeLines() writes matching sentences when a drive log is wanted.
// - Receive-time faults (duplicated lines, out-of-order lines, a clock jump) change the receive
//   times of Drive::lines, keep their arrival order, and rebuild the samples with DriveBuilder
//   exactly as a reader of that drive log would (sorting, counting, noting).
// Every injector returns the span it touched on the receive-time axis, under the kind name that
// estimator/screening.h uses for the matching flag.
#pragma once

#include <Eigen/Core>
#include <string>

#include "drivers/drive.h"
#include "drivers/status.h"
#include "estimator/simulation/simulator.h"

namespace navfuse {

struct InjectedFault {
  std::string kind;         // screening flag kind that should report it ("gps_jump", ...)
  double t_begin_s = kNaN;  // Unix s, receive-time axis (before any clock fault)
  double t_end_s = kNaN;
  size_t count = 0;  // samples, fixes or lines touched
};

// --- sample faults
// Fixes received in [t_begin_s, t_begin_s + length_s) moved by offset_en_m (east, north).
InjectedFault InjectGpsJump(Drive* d, double t_begin_s, double length_s,
                            const Eigen::Vector2d& offset_en_m);
// The fix at or after t_begin_s is repeated (position, speed, course, HDOP) with new times for
// length_s: a puck that keeps sending its last solution.
InjectedFault InjectFrozenGps(Drive* d, double t_begin_s, double length_s);
// No fix in [t_begin_s, t_begin_s + length_s).
InjectedFault InjectGpsDropout(Drive* d, double t_begin_s, double length_s);
// No IMU sample in [t_begin_s, t_begin_s + length_s).
InjectedFault InjectImuGap(Drive* d, double t_begin_s, double length_s);
// field_gauss added to the raw magnetometer for length_s (a truck, a bridge, a magnet).
InjectedFault InjectMagDisturbance(Drive* d, double t_begin_s, double length_s,
                                   const Eigen::Vector3d& field_gauss);
// Every fix and every GPS line removed.
InjectedFault RemoveAllGps(Drive* d);

// --- receive-time faults (on Drive::lines, samples rebuilt)
// Every nth IMU line in the span is received twice (the same text, the same time).
InjectedFault InjectDuplicateLines(Drive* d, double t_begin_s, double length_s, int every_nth);
// Every nth IMU line in the span swaps its receive time with the next IMU line (a buffered
// read stamped out of order).
InjectedFault InjectOutOfOrderLines(Drive* d, double t_begin_s, double length_s, int every_nth);
// From the first line at or after t_s on, the host clock reads jump_s earlier (NTP stepping
// the clock back): receive times go backwards once, then on as before.
InjectedFault InjectClockJumpBack(Drive* d, double t_s, double jump_s);

// The samples again from Drive::lines, through DriveBuilder as ReadDriveLog does (lines named
// "<source>:<index + 1>"). Keeps sources, origin and notes of the drive.
void RebuildSamplesFromLines(Drive* d, const std::string& source = "simulated");
// Drive::lines from the samples ($VNYMR, $GPGGA + $GPRMC), in receive-time order.
void ReencodeLines(Drive* d);

// --- whole-drive scenarios
// Default noise with the simulator's own defects off (GPS outliers, frozen repeats, dropout,
// dropped IMU samples, magnetic disturbances): the clean reference for screening.
SimulatorOptions CleanOptions(SimulatorOptions o);
// A drive without the calibration circles (loop only).
SimulatorOptions NoCirclesOptions(SimulatorOptions o);
// A car that stands still for the whole recording (engine idling, GPS wandering).
SimulatorOptions NeverMovingOptions(SimulatorOptions o);

}  // namespace navfuse
