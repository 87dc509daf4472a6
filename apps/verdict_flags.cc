#include "apps/verdict_flags.h"

namespace navfuse::apps {

void AddVerdictOptions(CLI::App* sub, VerdictOptions* o) {
  const std::string group = "Calibration verdict (good / marginal / poor, the worst check)";
  sub->add_option("--good-turns", o->good_turns,
                  "turns of heading for a good calibration: more turns average the "
                  "heading-dependent disturbances (the lab drives 4-5)")
      ->group(group)
      ->capture_default_str();
  sub->add_option("--marginal-turns", o->marginal_turns,
                  "turns below which it is poor: most headings seen only once")
      ->group(group)
      ->capture_default_str();
  sub->add_option("--good-residual", o->good_residual_rel,
                  "RMS ellipse residual / field up to which it is good (fraction; ArduPilot's "
                  "default COMPASS_CAL_FIT is 3-5% of the field)")
      ->group(group)
      ->capture_default_str();
  sub->add_option("--marginal-residual", o->marginal_residual_rel,
                  "residual / field above which it is poor: a disturbed field or a loose mount")
      ->group(group)
      ->capture_default_str();
  sub->add_option("--good-spread", o->good_radius_spread_rel,
                  "p5-p95 spread of the corrected radius / field up to which it is good "
                  "(fraction; a Gaussian residual spreads 3.3 times its RMS)")
      ->group(group)
      ->capture_default_str();
  sub->add_option("--marginal-spread", o->marginal_radius_spread_rel,
                  "radius spread / field above which it is poor: disturbed over part of the "
                  "circles")
      ->group(group)
      ->capture_default_str();
  sub->add_option("--good-field-factor", o->good_field_factor,
                  "horizontal field within this factor of the dipole model's at the GPS "
                  "position is good (the model is good to about 15%, plus sensor scale)")
      ->group(group)
      ->capture_default_str();
  sub->add_option("--marginal-field-factor", o->marginal_field_factor,
                  "beyond this factor it is poor: not the Earth's field as expected there "
                  "(units, shielding, a magnet nearby)")
      ->group(group)
      ->capture_default_str();
}

}  // namespace navfuse::apps
