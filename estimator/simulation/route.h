// The simulated drive's route: the road's heading and curvature along its length (Path), its
// grade (hills), the speed along it in time (SpeedPlan), and the circles-then-city-loop route
// scaled to a duration (FitRoute).
#pragma once

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "estimator/common/numeric.h"
#include "estimator/simulation/simulator.h"

namespace navfuse {
namespace simulation {

// a wrapped into [-pi, pi) by fmod. Not WrapAngle (numeric.h): the two round differently near
// the ends, and a seed must keep giving the same drive.
inline double WrapPi(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a < 0) a += 2.0 * kPi;
  return a - kPi;
}

// ---------------------------------------------------------------- path geometry
// Heading as a function of distance s along the road, from pieces with analytic curvature.
struct PathPiece {
  enum Kind { kStraight, kArc, kRamp, kHann } kind;
  double s0, len, psi0;
  double a = 0, b = 0;  // arc: kappa; ramp: kappa from a to b; hann: turn angle a
};

struct PathState {
  double psi = 0, kappa = 0, dkappa_ds = 0;
};

class Path {
 public:
  void Straight(double len) { Add({PathPiece::kStraight, s_end_, len, psi_end_}, 0.0); }
  void Arc(double kappa, double len) {
    Add({PathPiece::kArc, s_end_, len, psi_end_, kappa}, kappa * len);
  }
  void Ramp(double ka, double kb, double len) {
    Add({PathPiece::kRamp, s_end_, len, psi_end_, ka, kb}, 0.5 * (ka + kb) * len);
  }
  // A turn by `angle` whose curvature rises and falls as a Hann window over len.
  void Hann(double angle, double len) {
    Add({PathPiece::kHann, s_end_, len, psi_end_, angle}, angle);
  }

  PathState At(double s) const {
    PathState st;
    if (pieces_.empty() || s >= s_end_) {
      st.psi = psi_end_;
      return st;
    }
    auto it = std::upper_bound(pieces_.begin(), pieces_.end(), s,
                               [](double v, const PathPiece& p) { return v < p.s0; });
    const PathPiece& p = it == pieces_.begin() ? pieces_.front() : *(it - 1);
    const double ds = std::max(0.0, s - p.s0);
    const double u = p.len > 0 ? ds / p.len : 0.0;
    switch (p.kind) {
      case PathPiece::kStraight:
        st.psi = p.psi0;
        break;
      case PathPiece::kArc:
        st.psi = p.psi0 + p.a * ds;
        st.kappa = p.a;
        break;
      case PathPiece::kRamp: {
        const double dk = p.b - p.a;
        st.psi = p.psi0 + p.a * ds + 0.5 * dk * p.len * (u - std::sin(kPi * u) / kPi);
        st.kappa = p.a + 0.5 * dk * (1.0 - std::cos(kPi * u));
        st.dkappa_ds = 0.5 * dk * kPi * std::sin(kPi * u) / p.len;
        break;
      }
      case PathPiece::kHann: {
        const double w = 2.0 * kPi * u;
        st.psi = p.psi0 + p.a * (u - std::sin(w) / (2.0 * kPi));
        st.kappa = p.a / p.len * (1.0 - std::cos(w));
        st.dkappa_ds = p.a / p.len * 2.0 * kPi / p.len * std::sin(w);
        break;
      }
    }
    return st;
  }
  double length() const { return s_end_; }
  double end_heading() const { return psi_end_; }
  // The street turns (Hann pieces), as [start, start + length) along the road, in order.
  std::vector<std::pair<double, double>> Turns() const {
    std::vector<std::pair<double, double>> turns;
    for (const PathPiece& p : pieces_)
      if (p.kind == PathPiece::kHann) turns.emplace_back(p.s0, p.len);
    return turns;
  }

 private:
  void Add(PathPiece p, double turn) {
    if (p.len <= 0) return;
    pieces_.push_back(p);
    s_end_ += p.len;
    psi_end_ += turn;
  }
  std::vector<PathPiece> pieces_;
  double s_end_ = 0, psi_end_ = 0;
};

// Road grade along s: hills as one sine period of grade (up, then down), so altitude returns.
struct Hill {
  double s0, len, amplitude_rad;
};

struct GradeState {
  double grade = 0, dgrade_ds = 0;
};

GradeState GradeAt(const std::vector<Hill>& hills, double s);

// ---------------------------------------------------------------- speed plan
// Speed as a function of time: holds, and raised-cosine changes (finite jerk-free ends).
struct SpeedPiece {
  double t0, dur, s0, v0, v1;
};

struct SpeedState {
  double s = 0, v = 0, vdot = 0, vddot = 0;
};

class SpeedPlan {
 public:
  SpeedPlan(double accel, double brake) : accel_(accel), brake_(brake) {}

  void Hold(double dur) { Add(dur, v_end_); }
  void HoldDistance(double dist) {
    if (dist > 0 && v_end_ > 0) Add(dist / v_end_, v_end_);
  }
  double ChangeTime(double v0, double v1) const {
    if (v0 == v1) return 0.0;
    const double a = v1 > v0 ? accel_ : brake_;
    return std::max(1.0, kPi * std::fabs(v1 - v0) / (2.0 * a));
  }
  double ChangeDistance(double v0, double v1) const { return 0.5 * (v0 + v1) * ChangeTime(v0, v1); }
  void Change(double v1) { Add(ChangeTime(v_end_, v1), v1); }

  // Drives `len` metres, reaching v_out at its end, cruising at up to v_cruise.
  void Straight(double len, double v_out, double v_cruise) {
    const double v_in = v_end_;
    const double lo = std::max(v_in, v_out);
    auto need = [&](double vc) { return ChangeDistance(v_in, vc) + ChangeDistance(vc, v_out); };
    double vc = std::max(v_cruise, lo);
    if (need(vc) > len) {
      if (need(lo) > len) {
        // Too short for the comfortable limits: one firmer change.
        if (v_in + v_out > 0) Add(2.0 * len / (v_in + v_out), v_out);
        return;
      }
      double a = lo, b = vc;
      for (int i = 0; i < 60; ++i) {
        const double m = 0.5 * (a + b);
        (need(m) > len ? b : a) = m;
      }
      vc = a;
    }
    Change(vc);
    HoldDistance(len - need(vc));
    Change(v_out);
  }

  SpeedState At(double t) const {
    SpeedState st;
    if (pieces_.empty() || t >= t_end_) {
      st.s = s_end_ + v_end_ * std::max(0.0, t - t_end_);
      st.v = v_end_;
      return st;
    }
    auto it = std::upper_bound(pieces_.begin(), pieces_.end(), t,
                               [](double v, const SpeedPiece& p) { return v < p.t0; });
    const SpeedPiece& p = it == pieces_.begin() ? pieces_.front() : *(it - 1);
    const double tau = std::max(0.0, t - p.t0);
    const double dv = p.v1 - p.v0;
    if (dv == 0.0) {
      st.s = p.s0 + p.v0 * tau;
      st.v = p.v0;
      return st;
    }
    const double w = kPi * tau / p.dur;
    st.v = p.v0 + 0.5 * dv * (1.0 - std::cos(w));
    st.s = p.s0 + p.v0 * tau + 0.5 * dv * (tau - p.dur / kPi * std::sin(w));
    st.vdot = 0.5 * dv * kPi / p.dur * std::sin(w);
    st.vddot = 0.5 * dv * (kPi / p.dur) * (kPi / p.dur) * std::cos(w);
    return st;
  }

  double end_time() const { return t_end_; }
  double end_distance() const { return s_end_; }
  double end_speed() const { return v_end_; }
  // Standstills of at least min_s that start before t_max.
  int CountStops(double min_s, double t_max) const {
    int n = 0;
    for (size_t i = 0; i < pieces_.size(); ++i) {
      const SpeedPiece& p = pieces_[i];
      if (p.v0 == 0 && p.v1 == 0 && p.dur >= min_s && p.t0 < t_max) ++n;
    }
    return n;
  }

 private:
  void Add(double dur, double v1) {
    if (dur <= 0) return;
    pieces_.push_back({t_end_, dur, s_end_, v_end_, v1});
    s_end_ += 0.5 * (v_end_ + v1) * dur;
    t_end_ += dur;
    v_end_ = v1;
  }
  double accel_, brake_;
  std::vector<SpeedPiece> pieces_;
  double t_end_ = 0, s_end_ = 0, v_end_ = 0;
};

struct Route {
  Path path;
  SpeedPlan speed{1.0, 1.0};
  std::vector<Hill> hills;
  double loop_s0 = 0, loop_t0 = 0;
  std::vector<double> corner_t;  // times of the loop's corners (turn middle)
  std::vector<double> light_t;   // times of the loop's light stops
  double scale = 0;
};

// The loop scale whose drive lasts duration_s (the smallest loop when even that is too long);
// complete is false when the drive is cut short of the loop's end.
Route FitRoute(const SimulatorOptions& o, bool* complete);

}  // namespace simulation
}  // namespace navfuse
