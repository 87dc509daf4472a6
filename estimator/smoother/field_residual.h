#pragma once
// The magnetometer's field residual along the road: how large the error fixed to places is,
// over how many metres of road it holds, and how much of the offset D it leaves open.
//
// Besides the Earth field a car's magnetometer sees fields fixed to places (rebar, pipes,
// parked cars) that change over tens of metres of road: the slow error the smoother's
// magnetometer weight is set for (SmootherOptions::noise.mag_sigma_1s_rad). Its spread, and how far
// along the road it holds, are measured here from the residual at the solution.
//
// The semivariogram against distance along the road, gamma(d) = E[(r(s + d) - r(s))^2] / 2, is
// taken from pairs of moving samples on one straight (headings within straight_tolerance_deg):
// the calibration's heading-dependent residue is then the same for both samples of a pair and
// drops out, as does whatever mean the estimate left in. gamma(d) = nugget + sill (1 -
// exp(-d / l)) is fitted over a grid of l, weighted by the pairs per distance bin. An l at the
// top of the grid (half the longest lag) means the sill is not reached within the lags: l and
// sill are then NaN. This is the field's short scale: slower drifts, which the residual of
// simulated drives shows too, rise on beyond the lags and are not described.
//
// What this cannot give is the error of D. The field's mean over the drive, across magnetic
// north, turns the field as a change of D does, and the residual at the solution has it taken
// out (by D, and on a loop of few headings partly by the iron): on simulated drives a bound on D
// from the residual came out 2-3 times below D's actual error, where the formal sigma holds.
//
// Beyond the short scale, the residual can hold a part that stays along a street and changes at
// a turn: pairs far apart on one heading differ by less than pairs as far apart across a turn.
// That difference is the street part's variance; it holds over a street's length, as long as the
// drive keeps one heading (runs between turns). It is of two kinds, which pairs on one heading
// tell apart on a grid of streets: a street's own field (tram lines, buildings' steel), which a
// parallel street on the same heading does not share, and a residue of the calibration by
// heading, which it does. So the pairs on one heading are taken within one run of road or over
// every run, whichever differ less: within one run alone would miss a residue by heading where
// a street's far ends differ (all four recordings), over every run alone a street's own field on
// a grid (the simulator's mag_street_gauss).
//
// Distance along the road treats a revisited place as new road (circles, a second lap).
#include <cstddef>
#include <vector>

#include "drivers/samples.h"

namespace navfuse {

struct FieldResidualSample {
  double distance_m = 0;   // along the road since the start (non-decreasing)
  double heading_rad = 0;  // unwrapped
  double speed_m_s = 0;
  // The residual of the corrected, levelled horizontal field against the Earth field the
  // heading gives: along magnetic north and 90 deg clockwise of it (east of it), gauss.
  double along_gauss = 0, across_gauss = 0;
  bool used = true;  // false: left out (no magnetometer factor, a transient field)
};

struct FieldResidualOptions {
  double min_speed_m_s = 2.0;                      // pairs only while moving (a stop is one place)
  double straight_tolerance_deg = 3.0;             // pairs only on one heading (see above)
  double bin_m = 5.0;                              // semivariogram bin width, m
  double max_lag_m = 300.0;                        // longest pair distance, m
  int min_pairs_per_bin = 30;                      // bins with fewer pairs are left out of the fit
  int min_bins = 6;                                // fewer usable bins: no fit
  double min_length_m = 1.0, max_length_m = 75.0;  // range of the correlation length searched
  // The street part: pairs street_min_lag_m to street_max_lag_m apart (beyond the short scale,
  // whose length the recordings show at 9-40 m), on one heading (within one run of road, or
  // over every run) against turned by at least turn_deg; a run ends where the heading leaves
  // its start by half of turn_deg.
  double street_min_lag_m = 80.0, street_max_lag_m = 640.0;
  double turn_deg = 90.0;
  double street_step_m = 5.0;    // samples closer along the road than this are one (m)
  long min_street_pairs = 1000;  // fewer pairs of either kind: not measured
  int street_blocks = 8;         // spans of road for its standard error
};

struct FieldResidualStats {
  size_t samples = 0;                                    // samples used
  double distance_m = kNaN;                              // road covered by them
  double sd_along_gauss = kNaN, sd_across_gauss = kNaN;  // robust (1.4826 x MAD)
  // The across-field semivariogram (gauss^2) by distance bin (the pairs' mean distance, m), and
  // its fit.
  std::vector<double> lag_m, semivariance_gauss2;
  std::vector<long> pairs;
  double nugget_gauss2 = kNaN, sill_gauss2 = kNaN, correlation_m = kNaN;
  // The street part (see above): its variance, gauss^2 (0 where the turned pairs differ by no
  // more), the standard error of that difference (from the spans of road; NaN: fewer than 3
  // with pairs), and the length it holds over, E[L^2] / E[L] of the runs between turns, m (what
  // an exponential correlation of length l holds over is 2 l).
  double street_gauss2 = kNaN, street_se_gauss2 = kNaN, street_length_m = kNaN;
};

// samples in time order.
FieldResidualStats AnalyseFieldResidual(const std::vector<FieldResidualSample>& samples,
                                        const FieldResidualOptions& options = {});

}  // namespace navfuse
