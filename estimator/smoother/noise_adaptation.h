// Adapt the noise levels: after the first solve the residuals say how noisy the drive is
// (the lateral density, the accel bias walk, the errors-in-variables ratio), and the
// magnetometer's field residual says where transient fields are. Each adaptation runs once
// and says whether the problem must be built and solved again.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "estimator/smoother/field_residual.h"
#include "estimator/smoother/problem_builder.h"
#include "estimator/smoother/smoother_internal.h"

namespace navfuse {
namespace smoother {

// Which adaptations are still to run.
struct AdaptationState {
  explicit AdaptationState(const SmootherOptions& o)
      : lateral_adapted(!o.adapt.adapt_lateral_noise),
        walk_adapted(!o.adapt.adapt_accel_bias_walk),
        mag_adapted(!o.adapt.adapt_mag_noise),
        transients_checked(!o.adapt.reject_mag_transients) {}
  // A solve whose residuals are to set the noise levels may stop early.
  bool Pending() const { return !lateral_adapted || !walk_adapted || !mag_adapted; }
  bool lateral_adapted, walk_adapted, mag_adapted, transients_checked;
};

// The lateral density, the accel bias walk and the magnetometer's sigma in *eff from the
// residuals of the solve of built at s, each once (state); the errors-in-variables ratio into
// p's lateral increments. True when the levels moved enough to solve again. o: the levels as the
// user gave them.
bool AdaptNoiseLevels(const Built& built, const SmootherOptions& o, const State& s, Prepared* p,
                      AdaptationState* state, SmootherOptions* eff,
                      std::vector<std::string>* notes);

// Knots inside transient fields (SmootherOptions::adapt.reject_mag_transients): their magnetometer
// factors are dropped from p. Returns a note, empty when nothing was dropped.
std::string RejectMagTransients(const SmootherOptions& o, const State& s, Prepared* p);

// RejectMagTransients once more at a solution; true when it dropped knots.
bool RecheckMagTransients(const SmootherOptions& o, const State& s, Prepared* p,
                          std::vector<std::string>* notes);

// The magnetometer's field residual at knot k (it must have magnetometer samples), gauss, body
// axes: the tilt-compensated corrected field minus the Earth field the heading gives.
Eigen::Vector2d KnotFieldResidual(const Prepared& p, const State& s, int k);

// The field residual at every knot along the road (FieldResidualSample), NaN where the knot has
// no magnetometer samples.
std::vector<FieldResidualSample> FieldResidualSamples(const Prepared& p, const State& s);

// The magnetometer's per-second sigma, rad, that a field fixed to places with the residual
// statistics st (gauss; B_h in gauss) gives a drive at these knot speeds (m/s, knot interval
// dt_s), as SmootherAdaptOptions::adapt_mag_noise describes; unclamped. NaN where st has no sill
// or no knot moves.
double MagSigma1sFromField(const FieldResidualStats& st, double b_h_gauss,
                           const std::vector<double>& speed_m_s, double dt_s,
                           const SmootherOptions& o);

}  // namespace smoother
}  // namespace navfuse
