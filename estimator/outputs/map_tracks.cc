#include "estimator/outputs/map_tracks.h"

namespace navfuse {

std::vector<Track> JobTracks(const JobResults& r) {
  std::vector<Track> tracks;
  if (const BaselineResult* b = r.baseline) {
    if (b->has_gps) {
      Track g{"GPS", {}};
      for (const GpsFix& f : r.drive->gps)
        g.points.push_back({f.utc_s, f.lat_deg, f.lon_deg, f.alt_m});
      tracks.push_back(g);
      Trajectory dr = BaselineTrajectory(*b);
      tracks.push_back(TrackFromTrajectory("dead reckoning (baseline)", dr));
    }
  }
  if (r.smoother)
    tracks.push_back(TrackFromTrajectory("smoother", SmootherTrajectory(*r.smoother)));
  if (r.outage && !r.outage->solution.knots.empty())
    tracks.push_back(TrackFromTrajectory("smoother, GPS removed in the outage windows",
                                         SmootherTrajectory(r.outage->solution)));
  return tracks;
}

}  // namespace navfuse
