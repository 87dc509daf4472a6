#include "estimator/smoother/problem_builder.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "estimator/smoother/held_blocks.h"
#include "factors/accel_velocity_factor.h"
#include "factors/bias_random_walk_factor.h"
#include "factors/gps_position_factor.h"
#include "factors/gps_velocity_factor.h"
#include "factors/gps_wander_factor.h"
#include "factors/gyro_integration_factor.h"
#include "factors/kinematics_factor.h"
#include "factors/lateral_accel_factor.h"
#include "factors/magnetometer_factor.h"
#include "factors/prior_factor.h"
#include "factors/stationary_heading_factor.h"
#include "factors/zero_velocity_factor.h"

namespace navfuse {
namespace smoother {
namespace {

// Adds factor f (kept by out: the problem does not own it) over blocks, with loss.
template <typename... Blocks>
ceres::ResidualBlockId Add(Built* out, ceres::CostFunction* f, ceres::LossFunction* loss,
                           Blocks*... blocks) {
  out->cost_functions.emplace_back(f);
  return out->problem->AddResidualBlock(f, loss, blocks...);
}

// Per knot interval: gyro integration, accel-velocity (moving) or held heading (stopped),
// lateral acceleration and kinematics; across an IMU gap loose walks and kinematics.
void AddIntervalFactors(const Prepared& p, const SmootherOptions& o,
                        ceres::LossFunction* lateral_loss, State* s, Built* out) {
  ceres::Problem& pr = *out->problem;
  const int K = p.num_knots;
  const double dt = p.dt;
  for (int k = 0; k < K; ++k) {
    pr.AddParameterBlock(&s->heading[k], 1);
    pr.AddParameterBlock(&s->speed[k], 1);
    pr.AddParameterBlock(s->position[k].data(), 2);
  }
  auto add_kinematics = [&](int k) {
    const double q = o.noise.kinematics_noise_m_rts * o.noise.kinematics_noise_m_rts * dt;
    Add(out, KinematicsFactor::Create(dt, Eigen::Matrix2d::Identity() * q), nullptr,
        s->position[k].data(), s->position[k + 1].data(), &s->heading[k], &s->heading[k + 1],
        &s->speed[k], &s->speed[k + 1]);
  };
  for (int k = 0; k + 1 < K; ++k) {
    const double c = p.inc.covered_s[k];
    if (c < o.knots.gap_coverage_fraction * dt) {
      // An IMU gap: nothing measures the turn or the acceleration, but the car still moves
      // continuously. The kinematics keep tying the positions to heading and speed, which may
      // change as much as a car does (loose random walks); without them the two sides of the
      // gap were held together by GPS alone and the time offset drifted.
      Add(out, BiasRandomWalkFactor::Create(o.noise.gap_heading_walk_rad_rts, dt), nullptr,
          &s->heading[k], &s->heading[k + 1]);
      Add(out, BiasRandomWalkFactor::Create(o.noise.gap_speed_walk_m_s_rts, dt), nullptr,
          &s->speed[k], &s->speed[k + 1]);
      add_kinematics(k);
      continue;
    }
    const int j = p.bias_index[k];
    Add(out,
        GyroIntegrationFactor::Create(p.inc.dpsi[k], c, o.noise.gyro_noise_rad_rts * std::sqrt(c)),
        nullptr, &s->heading[k], &s->heading[k + 1], &s->gyro_bias[j]);
    const bool stopped = p.stationary[k] && p.stationary[k + 1];
    if (!stopped) {
      // While the car stands accel x is idle vibration: it would pull the scale towards 0.
      const ceres::ResidualBlockId aid =
          Add(out,
              AccelVelocityFactor::Create(
                  p.inc.accel[k],
                  std::max(o.noise.accel_noise_m_s_rts * std::sqrt(c), p.inc.accel_sigma_floor[k])),
              nullptr, &s->speed[k], &s->speed[k + 1], &s->accel_bias[j], &s->velocity_scale,
              AccelXArm(s, o.model.accel_x_arm_is_x_c), &s->mount_yaw);
      // The walk's check looks where GPS holds the speed (not in outage windows).
      if (c > o.knots.full_coverage_fraction * dt &&
          !InAny(p.t0_unix + (k + 0.5) * dt, o.gps_excluded_s)) {
        out->accel.push_back(aid);
        out->accel_index.push_back(k);
      }
    } else {
      Add(out, StationaryHeadingFactor::Create(o.noise.stationary_heading_sigma_rad), nullptr,
          &s->heading[k], &s->heading[k + 1]);
    }
    const ceres::ResidualBlockId lateral_id = Add(
        out,
        LateralAccelFactor::Create(
            p.inc.lateral[k],
            std::max(o.noise.lateral_noise_m_s2_rts / std::sqrt(c), p.inc.lateral_sigma_floor[k])),
        lateral_loss, &s->speed[k], &s->speed[k + 1], &s->gyro_bias[j], &s->x_c, &s->lateral_bias,
        &s->mount_yaw);
    if (!stopped && c > o.knots.full_coverage_fraction * dt) {
      out->lateral.push_back(lateral_id);
      out->lateral_index.push_back(k);
    }
    add_kinematics(k);
  }
}

// Per knot: zero velocity at stops, the magnetometer where its factor is used.
void AddKnotFactors(const Prepared& p, const SmootherOptions& o, ceres::LossFunction* mag_loss,
                    State* s, Built* out) {
  const int K = p.num_knots;
  const double dt = p.dt;
  for (int k = 0; k < K; ++k) {
    if (p.stationary[k])
      Add(out, ZeroVelocityFactor::Create(o.noise.zero_velocity_sigma_m_s), nullptr, &s->speed[k]);
    if (p.mag_ok[k]) {
      const double var = MagnetometerKnotVariance(o, s->speed[k], dt);
      Add(out, MagnetometerFactor::Create(p.mag[k], 1.0, Eigen::Matrix2d::Identity() * var),
          mag_loss, &s->heading[k], s->hard_iron.data(), s->soft_h.data(), s->soft_v.data(),
          &s->heading_offset);
    }
  }
}

// Per fix: position and, where the receiver gave it, velocity; the wander between its knots.
void AddGpsFactors(const Prepared& p, const SmootherOptions& o, ceres::LossFunction* gps_loss,
                   double tau_bracket, State* s, Built* out) {
  const int K = p.num_knots;
  const double dt = p.dt;
  const double tw = o.knots.gps_wander_knot_interval_s;
  const int num_wander = static_cast<int>(s->wander.size());
  for (const FixPoint& f : p.fixes) {
    if (f.excluded) continue;
    const double t_imu = f.t - tau_bracket;
    const int k = std::clamp(static_cast<int>(std::floor(t_imu / dt)), 0, K - 2);
    const int i = std::clamp(static_cast<int>(std::floor(f.t / tw)), 0, num_wander - 2);
    const double beta = std::clamp(f.t / tw - i, 0.0, 1.0);
    Add(out,
        GpsPositionFactor::Create(f.en, f.t, k * dt, dt, beta,
                                  Eigen::Matrix2d::Identity() * f.sigma_m * f.sigma_m),
        gps_loss, s->position[k].data(), s->position[k + 1].data(), &s->heading[k],
        &s->heading[k + 1], &s->time_offset, &s->antenna_x, s->wander[i].data(),
        s->wander[i + 1].data());
    ++out->gps_used;
    // The acceleration's span: gps_velocity_span_knots (at least 1: the span's knots are other
    // blocks than the bracket's) either side of the bracket. A fix too near the drive's ends
    // for one goes without its velocity.
    const int span = std::max(1, o.model.gps_velocity_span_knots);
    const int a = k - span, b = k + 1 + span;
    if (o.model.use_gps_velocity && f.receiver_velocity &&
        f.speed >= o.model.gps_velocity_min_speed_m_s && a >= 0 && b < K) {
      const double sv = o.noise.gps_velocity_sigma_m_s * f.hdop;
      Add(out,
          GpsVelocityFactor::Create(
              f.speed * Eigen::Vector2d(std::sin(f.course), std::cos(f.course)), f.t, tau_bracket,
              k * dt, dt, a * dt, b * dt, Eigen::Matrix2d::Identity() * sv * sv),
          gps_loss, &s->heading[k], &s->heading[k + 1], &s->speed[k], &s->speed[k + 1],
          &s->time_offset, &s->antenna_x, &s->heading[a], &s->heading[b], &s->speed[a],
          &s->speed[b]);
      ++out->gps_velocity_used;
    }
  }
  for (int i = 0; i + 1 < num_wander; ++i)
    Add(out, GpsWanderFactor::Create(o.noise.gps_wander_sigma_m, o.noise.gps_wander_tau_s, tw),
        nullptr, s->wander[i].data(), s->wander[i + 1].data());
  // The wander's level is what GPS cannot tell from the truth: its stationary distribution is
  // the prior (on the first knot; the process carries it).
  Add(out,
      PriorFactor<2>::Create(
          Eigen::Vector2d::Zero(),
          Eigen::Matrix2d::Identity() * o.noise.gps_wander_sigma_m * o.noise.gps_wander_sigma_m),
      nullptr, s->wander[0].data());
}

// The gyro and accel biases' random walks between bias knots.
void AddBiasWalks(const Prepared& p, const SmootherOptions& o, State* s, Built* out) {
  ceres::Problem& pr = *out->problem;
  for (int j = 0; j + 1 < p.num_bias; ++j) {
    Add(out, BiasRandomWalkFactor::Create(o.noise.gyro_bias_walk_rad_s_rts, p.bias_dt), nullptr,
        &s->gyro_bias[j], &s->gyro_bias[j + 1]);
    Add(out, BiasRandomWalkFactor::Create(o.noise.accel_bias_walk_m_s2_rts, p.bias_dt), nullptr,
        &s->accel_bias[j], &s->accel_bias[j + 1]);
  }
  // Bias knots no interval uses (IMU gaps at the end) still need to be determined.
  for (int j = 0; j < p.num_bias; ++j) {
    if (!pr.HasParameterBlock(&s->gyro_bias[j])) pr.AddParameterBlock(&s->gyro_bias[j], 1);
    if (!pr.HasParameterBlock(&s->accel_bias[j])) pr.AddParameterBlock(&s->accel_bias[j], 1);
  }
}

// The global blocks' priors (or their constancy), each with why.
void AddPriors(const Prepared& p, const SmootherOptions& o, const SmootherPrior* prior, State* s,
               Built* out) {
  ceres::Problem& pr = *out->problem;
  // --- priors, each with why
  // x_c: a dashboard mount sits about a metre ahead of the rear axle; weak, the lateral factor
  // decides where the drive has turns.
  Add(out, PriorFactor<1>::Create(o.priors.x_c_prior_m, o.priors.x_c_prior_sigma_m), nullptr,
      &s->x_c);
  // accel x's own arm, where it has one: the same prior (a drive without turns leaves it there).
  if (!o.model.accel_x_arm_is_x_c)
    Add(out, PriorFactor<1>::Create(o.priors.x_c_prior_m, o.priors.x_c_prior_sigma_m), nullptr,
        &s->accel_x_arm);
  // s_a: an accelerometer's scale is within a few percent of 1.
  Add(out, PriorFactor<1>::Create(1.0, o.priors.velocity_scale_prior_sigma), nullptr,
      &s->velocity_scale);
  // tau: receive latency of a GPS puck is well under a second.
  if (o.model.estimate_time_offset) {
    Add(out, PriorFactor<1>::Create(0.0, o.priors.time_offset_prior_sigma_s), nullptr,
        &s->time_offset);
  } else {
    pr.SetParameterBlockConstant(&s->time_offset);
  }
  // x_a: a puck on the dashboard or the roof sits 0-2 m ahead of the rear axle; weak, the turns
  // decide (in them the antenna's track and course lead the axle's).
  if (o.model.estimate_antenna_arm) {
    Add(out, PriorFactor<1>::Create(o.priors.antenna_x_prior_m, o.priors.antenna_x_prior_sigma_m),
        nullptr, &s->antenna_x);
  } else {
    pr.SetParameterBlockConstant(&s->antenna_x);
  }
  // b_y: mounting roll and accel y offset, a fraction of a m/s^2.
  Add(out, PriorFactor<1>::Create(0.0, o.priors.lateral_bias_prior_sigma_m_s2), nullptr,
      &s->lateral_bias);
  // m: a mount a few degrees off the car's axis; the turns decide (their lateral acceleration in
  // accel x, the forward one in accel y).
  if (o.model.estimate_mount_yaw) {
    Add(out, PriorFactor<1>::Create(0.0, o.priors.mount_yaw_prior_sigma_deg * kDeg), nullptr,
        &s->mount_yaw);
  } else {
    pr.SetParameterBlockConstant(&s->mount_yaw);
  }
  // Vertical iron: driving barely sees it (tilts of a few degrees). b_z from the dipole dip
  // (c_z = tan(dip) in the B_h = 1 gauge), S_xz = S_yz = 0, S_zz = horizontal scale.
  const double scale =
      std::sqrt(std::max(1e-9, s->soft_h[0] * s->soft_h[2] - s->soft_h[1] * s->soft_h[1]));
  if (o.model.estimate_vertical_iron) {
    const double dip = p.inclination_deg * kDeg;
    const double dcz = o.priors.inclination_sigma_deg * kDeg / (std::cos(dip) * std::cos(dip));
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    cov(0, 0) = cov(1, 1) = 1.0;  // horizontal hard iron: unconstrained by this prior
    cov(2, 2) = std::pow(dcz / scale, 2);
    Eigen::Vector3d b0(s->hard_iron[0], s->hard_iron[1], s->hard_iron[2]);
    if (prior) {
      // The circles calibration: its hard iron with at least the floor sigma.
      for (int i = 0; i < 3; ++i) {
        double sg = prior->sigma.hard_iron_gauss[i];
        if (!std::isfinite(sg) || sg <= 0) sg = 0.0;
        sg = std::max(sg, o.priors.calibration_prior_min_sigma_gauss);
        if (i < 2)
          cov(i, i) = sg * sg;
        else
          cov(2, 2) = std::min(cov(2, 2), sg * sg);
      }
      b0 = prior->calibration.hard_iron_gauss;
    }
    Add(out, PriorFactor<3>::Create(b0, cov), nullptr, s->hard_iron.data());
    const double sv = o.priors.vertical_soft_iron_prior_rel * scale;
    Add(out,
        PriorFactor<3>::Create(Eigen::Vector3d(0.0, 0.0, scale),
                               Eigen::Matrix3d::Identity() * sv * sv),
        nullptr, s->soft_v.data());
    // S_xz, S_yz as initialised (0): see estimate_vertical_coupling.
    if (!o.model.estimate_vertical_coupling)
      pr.SetManifold(s->soft_v.data(), new ceres::SubsetManifold(3, {0, 1}));
  } else {
    pr.SetParameterBlockConstant(s->soft_v.data());
    pr.SetManifold(s->hard_iron.data(), new ceres::SubsetManifold(3, {2}));
    if (prior) {
      Eigen::Matrix3d cov = Eigen::Matrix3d::Identity();
      for (int i = 0; i < 2; ++i) {
        double sg = prior->sigma.hard_iron_gauss[i];
        if (!std::isfinite(sg) || sg <= 0) sg = 0.0;
        sg = std::max(sg, o.priors.calibration_prior_min_sigma_gauss);
        cov(i, i) = sg * sg;
      }
      Add(out, PriorFactor<3>::Create(prior->calibration.hard_iron_gauss, cov), nullptr,
          s->hard_iron.data());
    }
  }
}

}  // namespace

std::vector<GlobalBlock> GlobalBlocks(State* s, const SmootherOptions& o) {
  return {
      {"hard_iron", s->hard_iron.data(), 3, true},
      {"soft_iron_horizontal", s->soft_h.data(), 3, true},
      {"heading_offset", &s->heading_offset, 1, true},
      {"velocity_scale", &s->velocity_scale, 1, true},
      {"x_c", &s->x_c, 1, true},
      {"lateral_bias", &s->lateral_bias, 1, true},
      {"soft_iron_vertical", s->soft_v.data(), 3, o.model.estimate_vertical_iron},
      {"gps_time_offset", &s->time_offset, 1, o.model.estimate_time_offset},
      {"gps_antenna_x", &s->antenna_x, 1, o.model.estimate_antenna_arm},
      {"accel_x_arm", &s->accel_x_arm, 1, !o.model.accel_x_arm_is_x_c},
      {"mount_yaw", &s->mount_yaw, 1, o.model.estimate_mount_yaw},
  };
}

Built BuildProblem(const Prepared& p, const SmootherOptions& o, const SmootherPrior* prior,
                   double tau_bracket, State* s) {
  Built out;
  ceres::Problem::Options popt;
  // The factors and losses are Built's: a problem that owns them keeps a map of their reference
  // counts, filled as they are added and walked as it is destroyed.
  popt.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  popt.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  // Ceres' checks look for blocks that alias one another and for a block given twice to one
  // factor. Neither can happen here: every block is one whole element of a State member (a
  // vector's element or a scalar or array member) added with that element's size, and each
  // factor takes distinct elements (knots k and k + 1, the velocity span's a < k < k + 1 < b,
  // wander knots i and i + 1). SmootherSolverOptions::check_problem turns them on.
  popt.disable_all_safety_checks = !o.solver.check_problem;
  out.problem = std::make_unique<ceres::Problem>(popt);
  // Up to six factors a knot, two a fix, two a bias knot, one a wander knot, the priors.
  out.cost_functions.reserve(6 * static_cast<size_t>(p.num_knots) + 2 * p.fixes.size() +
                             2 * static_cast<size_t>(p.num_bias) + s->wander.size() + 16);
  // Each loss is shared by its factor family.
  out.loss_functions.emplace_back(new ceres::HuberLoss(o.robust.gps_huber_sigmas));
  ceres::LossFunction* gps_loss = out.loss_functions.back().get();
  out.loss_functions.emplace_back(new ceres::CauchyLoss(o.robust.mag_cauchy_sigmas));
  ceres::LossFunction* mag_loss = out.loss_functions.back().get();
  out.loss_functions.emplace_back(new ceres::HuberLoss(o.robust.lateral_huber_sigmas));
  ceres::LossFunction* lateral_loss = out.loss_functions.back().get();
  AddIntervalFactors(p, o, lateral_loss, s, &out);
  AddKnotFactors(p, o, mag_loss, s, &out);
  AddGpsFactors(p, o, gps_loss, tau_bracket, s, &out);
  AddBiasWalks(p, o, s, &out);
  AddPriors(p, o, prior, s, &out);
  HoldBlocks(p, o, s, out.problem.get());
  return out;
}

}  // namespace smoother
}  // namespace navfuse
