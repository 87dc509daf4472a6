#include "estimator/outputs/map_tracks.h"

#include <cmath>

#include "estimator/common/decimation.h"

namespace navfuse {
namespace {

bool IsValid(const TrackPoint& p) { return std::isfinite(p.lat_deg) && std::isfinite(p.lon_deg); }

}  // namespace

Track DecimatedTrack(const Track& t, double interval_s) {
  Track out{t.name, {}};
  const std::vector<TrackPoint>& p = t.points;
  std::vector<double> run_t;
  for (size_t k = 0; k < p.size();) {
    if (!IsValid(p[k])) {
      out.points.push_back(p[k]);  // one gap point stands for the whole gap
      while (k < p.size() && !IsValid(p[k])) ++k;
      continue;
    }
    const size_t first = k;
    run_t.clear();
    for (; k < p.size() && IsValid(p[k]); ++k) run_t.push_back(p[k].time_s);
    for (size_t i : DecimatedRows(run_t, interval_s)) out.points.push_back(p[first + i]);
  }
  return out;
}

std::vector<Track> JobTracks(const JobResults& r) {
  std::vector<Track> tracks;
  if (const BaselineResult* b = r.baseline) {
    if (b->has_gps) {
      Track g{"GPS", {}};
      for (const GpsFix& f : r.drive->gps)
        g.points.push_back({f.utc_s, f.lat_deg, f.lon_deg, f.alt_m});
      tracks.push_back(g);
      tracks.push_back(TrackFromTrajectory("dead reckoning (baseline)",
                                           BaselineTrajectory(*b, kTrackIntervalS)));
    }
  }
  if (r.smoother)
    tracks.push_back(DecimatedTrack(
        TrackFromTrajectory("smoother", SmootherTrajectory(*r.smoother)), kTrackIntervalS));
  if (r.outage && !r.outage->solution.knots.empty())
    tracks.push_back(
        DecimatedTrack(TrackFromTrajectory("smoother, GPS removed in the outage windows",
                                           SmootherTrajectory(r.outage->solution)),
                       kTrackIntervalS));
  return tracks;
}

}  // namespace navfuse
