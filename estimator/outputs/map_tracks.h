// The tracks a job writes as tracks.{geojson,kml,gpx,csv}: GPS, the baseline's dead reckoning,
// the smoother, and the smoother without the outage windows' fixes, as far as the job ran them.
#pragma once

#include <vector>

#include "estimator/outputs/exports.h"
#include "estimator/outputs/job_results.h"

namespace navfuse {

std::vector<Track> JobTracks(const JobResults& r);

}  // namespace navfuse
