// GPS fixes whose altitude no road allows (prepared_drive.cc, outages.cc). A car's altitude
// changes by at most the road's grade times the path it drives, so of the fixes the longest run
// whose altitudes agree by that rule is kept, and a fix outside it is suspect. Multipath and a
// poor constellation move the altitude most and the horizontal position with it: on the
// makiseyuki recording the 72 fixes outside the run (30-60 m above the road for 10-40 s at a
// time) are 4.1 m from the smoothed track, the others 2.2 m, and 9.6 m from the track smoothed
// with them down-weighted; on the other three recordings one fix in 2000 is outside. The outage
// figures are given over the trusted fixes beside every fix (OutageResult::trusted_rms_m).
#pragma once

#include <string>
#include <vector>

#include "drivers/samples.h"

namespace navfuse {

struct GpsAltitudeOptions {
  bool check = true;  // false: every fix trusted
  // Steepest grade a drive climbs, rise over run: steep streets and garage ramps stay under it.
  double max_grade = 0.15;
  double margin_m = 3.0;    // the altitude's own noise between two fixes, m
  double drift_m_s = 0.05;  // the altitude's slow wander between two fixes, m/s (a stop's)
  // The kept run steps over suspect fixes lasting at most this, s; a longer disagreement is not
  // judged (either side could be the road), each side is checked on its own.
  double horizon_s = 120.0;
  // A suspect fix's position sigma per axis at least this, m; 0: weighted as any fix. Raised to
  // 10 m (their error above) the makiseyuki outage figure over the trusted fixes moves 3.47 ->
  // 3.33 m pooled over three phases but 2.63 -> 2.67 at the default one, and s_a 1.0071 ->
  // 1.0130 (0.7 sigma): no clear gain, so not by default (docs/decisions.md).
  double suspect_sigma_m = 0.0;
};

// suspect[i] for gps[i] (fixes without a time, position or altitude are never suspect); all
// false when !o.check.
std::vector<bool> GpsAltitudeSuspects(const std::vector<GpsFix>& gps, const GpsAltitudeOptions& o);

// "GPS: 72 fixes at altitudes no road allows (85-93 s, ...: up to 45 m from the road's); ..." or
// "" when none is suspect. t0_s: the time the spans count from (Unix s).
std::string GpsAltitudeNote(const std::vector<GpsFix>& gps, const std::vector<bool>& suspect,
                            const GpsAltitudeOptions& o, double t0_s);

}  // namespace navfuse
