// The tracks a job writes as tracks.{geojson,kml,gpx,csv}: GPS, the baseline's dead reckoning,
// the smoother, and the smoother without the outage windows' fixes, as far as the job ran them.
#pragma once

#include <vector>

#include "estimator/outputs/exports.h"
#include "estimator/outputs/job_results.h"

namespace navfuse {

// s between the points of the estimated tracks: at 5 Hz a map's line stays within centimetres
// of the path (0.2 s at 15 m/s on a 20 m turn radius: a chord 6 cm off the arc) with an eighth
// of the IMU's 40 Hz points. GPS keeps every fix.
constexpr double kTrackIntervalS = 0.2;

std::vector<Track> JobTracks(const JobResults& r);

// The points of t that DecimatedRows (estimator/common/decimation.h) keeps for interval_s,
// taken within each run of valid points, so that every gap stays where it was (as one gap
// point).
Track DecimatedTrack(const Track& t, double interval_s);

}  // namespace navfuse
