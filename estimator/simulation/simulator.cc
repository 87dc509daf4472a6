#include "estimator/simulation/simulator.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <random>

#include "drivers/drive_log.h"
#include "drivers/sentences.h"
#include "estimator/common/local_frame.h"

namespace navfuse {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

double WrapPi(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a < 0) a += 2.0 * kPi;
  return a - kPi;
}

// ---------------------------------------------------------------- random numbers
// std:: distributions are implementation-defined; these are not.
uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

class Rng {
 public:
  Rng(uint64_t seed, uint64_t stream) : eng_(SplitMix64(seed ^ SplitMix64(stream))) {}
  double Uniform() { return static_cast<double>(eng_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double Normal() {  // Box-Muller, both values used
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = Uniform();
    while (u1 <= 0.0) u1 = Uniform();
    const double u2 = Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * kPi * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * kPi * u2);
  }
  double Clipped(double sigma) {  // normal, clipped at 3 sigma
    return sigma * std::clamp(Normal(), -3.0, 3.0);
  }

 private:
  std::mt19937_64 eng_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// One stream per noise source, so switching one off leaves the others as they were.
enum StreamId : uint64_t {
  kGyroStream = 1,
  kAccelStream,
  kMagStream,
  kAhrsStream,
  kImuTimeStream,
  kImuDropStream,
  kGpsErrorStream,
  kGpsDefectStream,
  kGpsTimeStream,
  kHdopStream,
  kDisturbanceStream,
  kBiasStream,
  kCamberStream,
  kMagEnvironmentStream,
};

// First-order Gauss-Markov process with stationary sigma and time constant tau.
class GaussMarkov {
 public:
  GaussMarkov(double sigma, double tau_s, Rng* rng) : sigma_(sigma), tau_s_(tau_s), rng_(rng) {
    x_ = sigma_ > 0 ? sigma_ * rng_->Normal() : 0.0;
  }
  double Step(double dt) {
    if (sigma_ <= 0) return 0.0;
    const double a = std::exp(-dt / tau_s_);
    x_ = a * x_ + sigma_ * std::sqrt(1.0 - a * a) * rng_->Normal();
    return x_;
  }
  double value() const { return x_; }

 private:
  double sigma_, tau_s_;
  Rng* rng_;
  double x_ = 0.0;
};

// A Gauss-Markov process along the road (function of distance s), linear between grid points,
// so its value and slope are defined everywhere and it stands still when the car does.
class SpatialProcess {
 public:
  SpatialProcess(double sigma, double length_m, double s_max, Rng* rng) {
    if (sigma <= 0 || length_m <= 0) return;
    step_ = std::min(5.0, 0.1 * length_m);
    const int n = static_cast<int>(std::ceil(s_max / step_)) + 2;
    const double a = std::exp(-step_ / length_m);
    double x = sigma * rng->Normal();
    for (int i = 0; i < n; ++i) {
      x_.push_back(x);
      x = a * x + sigma * std::sqrt(1.0 - a * a) * rng->Normal();
    }
  }
  double At(double s, double* slope = nullptr) const {
    if (slope) *slope = 0.0;
    if (x_.size() < 2) return 0.0;
    const double u = std::clamp(s / step_, 0.0, x_.size() - 1.000001);
    const size_t i = static_cast<size_t>(u);
    const double d = x_[i + 1] - x_[i];
    if (slope) *slope = d / step_;
    return x_[i] + (u - i) * d;
  }

 private:
  double step_ = 1.0;
  std::vector<double> x_;
};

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

// Distance from the start of a symmetric Hann turn to the corner where its entry and exit
// tangents meet (found by integrating the turn).
double TangentDistance(double angle, double len) {
  Path p;
  p.Hann(angle, len);
  const int n = 400;
  double x = 0, y = 0;  // x: right of the entry direction, y: along it
  const double h = len / n;
  for (int i = 0; i < n; ++i) {
    const double s = i * h;
    // Simpson on each step.
    const double p0 = p.At(s).psi, p1 = p.At(s + 0.5 * h).psi, p2 = p.At(s + h).psi;
    x += h / 6.0 * (std::sin(p0) + 4.0 * std::sin(p1) + std::sin(p2));
    y += h / 6.0 * (std::cos(p0) + 4.0 * std::cos(p1) + std::cos(p2));
  }
  // Exit line (x, y) + t (sin a, cos a) meets x = 0.
  const double t = -x / std::sin(angle);
  return y + t * std::cos(angle);
}

// Road grade along s: hills as one sine period of grade (up, then down), so altitude returns.
struct Hill {
  double s0, len, amplitude_rad;
};

struct GradeState {
  double grade = 0, dgrade_ds = 0;
};

GradeState GradeAt(const std::vector<Hill>& hills, double s) {
  GradeState g;
  for (const Hill& h : hills) {
    if (s <= h.s0 || s >= h.s0 + h.len) continue;
    const double w = 2.0 * kPi * (s - h.s0) / h.len;
    g.grade += h.amplitude_rad * std::sin(w);
    g.dgrade_ds += h.amplitude_rad * 2.0 * kPi / h.len * std::cos(w);
  }
  return g;
}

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

// ---------------------------------------------------------------- the route
// The city loop as a polygon (east, north) in units scaled by the loop factor, starting where
// the circles end and heading north like them. The last two vertices are placed in metres so
// that the loop ends at the drive's start. 11 corners: 7 right, 4 left, two of 45 degrees.
struct LoopEdge {
  double east, north;   // the vertex this edge starts from (units)
  double cruise_m_s;    // cruise speed on the edge
  double light_stop_s;  // stop at a light on the edge (0: none)
};
constexpr LoopEdge kLoop[] = {
    {0.0, 0.0, 11.0, 25.0}, {0.0, 3.0, 9.0, 0.0},  {2.0, 3.0, 8.0, 0.0},  {2.0, 4.5, 13.0, 15.0},
    {4.5, 4.5, 12.0, 0.0},  {4.5, 2.0, 9.0, 0.0},  {3.5, 1.0, 10.0, 0.0}, {3.5, -1.0, 14.5, 20.0},
    {1.0, -1.0, 9.0, 0.0},  {1.0, 0.6, 8.0, 12.0}, {-0.5, 0.6, 6.0, 0.0}, {-0.5, 0.0, 6.0, 0.0},
};
constexpr int kLoopEdges = sizeof(kLoop) / sizeof(kLoop[0]);
constexpr double kLoopUnitM = 100.0;  // polygon unit at loop scale 1
constexpr double kLightStopAt = 0.8;  // where on its straight the light is
// Hills: (centre, length) as fractions of the loop's road length, and the sign and share of
// hill_grade_deg.
constexpr double kHills[][3] = {{0.12, 0.12, 1.0}, {0.45, 0.15, -0.8}, {0.78, 0.10, 0.7}};

struct Route {
  Path path;
  SpeedPlan speed{1.0, 1.0};
  std::vector<Hill> hills;
  double loop_s0 = 0, loop_t0 = 0;
  std::vector<double> corner_t;  // times of the loop's corners (turn middle)
  std::vector<double> light_t;   // times of the loop's light stops
  double scale = 0;
};

// Horizontal end point of a flat path from its start.
Eigen::Vector2d PathEnd(const Path& p) {
  Eigen::Vector2d x = Eigen::Vector2d::Zero();
  const int n = std::max(1, static_cast<int>(std::ceil(p.length() / 0.5)));
  const double h = p.length() / n;
  for (int i = 0; i < n; ++i) {
    const double a = p.At(i * h).psi, b = p.At((i + 0.5) * h).psi, c = p.At((i + 1) * h).psi;
    x += h / 6.0 *
         Eigen::Vector2d(std::sin(a) + 4 * std::sin(b) + std::sin(c),
                         std::cos(a) + 4 * std::cos(b) + std::cos(c));
  }
  return x;
}

// Vertices of the loop in metres: kLoopEdges + 1 points, the last one the drive's start.
std::vector<Eigen::Vector2d> LoopVertices(double scale, const Eigen::Vector2d& loop_start) {
  std::vector<Eigen::Vector2d> v;
  for (int i = 0; i < kLoopEdges; ++i)
    v.push_back(loop_start + kLoopUnitM * scale * Eigen::Vector2d(kLoop[i].east, kLoop[i].north));
  v.back().y() = 0.0;                    // the last corner level with the start...
  v.push_back(Eigen::Vector2d::Zero());  // ...which ends the loop
  return v;
}

struct Corner {
  double angle = 0, len = 0, tangent = 0, speed = 0;
};

struct LoopGeometry {
  std::vector<double> straight;  // per edge, between the turns
  std::vector<Corner> corner;    // per vertex; [0] and the end stay empty
  Corner lap_corner;             // from the last edge into the first, between laps
};

LoopGeometry Geometry(const SimulatorOptions& o, double scale, const Eigen::Vector2d& start) {
  const std::vector<Eigen::Vector2d> v = LoopVertices(scale, start);
  auto heading = [&](int e) {
    const Eigen::Vector2d d = v[e + 1] - v[e];
    return std::atan2(d.x(), d.y());
  };
  // The corner from edge `in` into edge `out`.
  auto corner = [&](int in, int out) {
    Corner k;
    k.angle = WrapPi(heading(out) - heading(in));
    k.len = 2.0 * std::fabs(k.angle) * o.turn_radius_m;
    k.tangent = TangentDistance(k.angle, k.len);
    k.speed = std::min({std::sqrt(o.lateral_accel_max_m_s2 * o.turn_radius_m), kLoop[in].cruise_m_s,
                        kLoop[out].cruise_m_s, o.max_speed_m_s});
    return k;
  };
  LoopGeometry g;
  g.corner.resize(kLoopEdges + 1);
  for (int i = 1; i < kLoopEdges; ++i) g.corner[i] = corner(i - 1, i);
  g.lap_corner = corner(kLoopEdges - 1, 0);
  for (int e = 0; e < kLoopEdges; ++e) {
    g.straight.push_back((v[e + 1] - v[e]).norm() - g.corner[e].tangent - g.corner[e + 1].tangent);
  }
  return g;
}

bool Fits(const SimulatorOptions& o, const LoopGeometry& g) {
  for (int e = 0; e < kLoopEdges; ++e) {
    const double room = (o.light_stops && kLoop[e].light_stop_s > 0) ? 60.0 : 10.0;
    if (g.straight[e] < room) return false;
  }
  return true;
}

// The rest, the circles and the pause: everything before the loop.
void BuildHead(const SimulatorOptions& o, Route* route) {
  Route& r = *route;
  r.speed = SpeedPlan(o.accel_max_m_s2, o.brake_max_m_s2);
  r.speed.Hold(o.start_rest_s);
  if (o.circles > 0) {
    const double vc = std::min(o.circle_speed_m_s, o.max_speed_m_s);
    const double kappa = (o.circles_clockwise ? 1.0 : -1.0) / o.circle_radius_m;
    const double ramp = 0.5 * o.circle_radius_m;
    const double arc = (2.0 * kPi * o.circles - std::fabs(kappa) * ramp) / std::fabs(kappa);
    r.path.Straight(30.0);
    r.speed.Straight(30.0, vc, vc);
    r.path.Ramp(0.0, kappa, ramp);
    r.path.Arc(kappa, arc);
    r.path.Ramp(kappa, 0.0, ramp);
    r.speed.HoldDistance(2.0 * ramp + arc);
    r.path.Straight(40.0);
    r.speed.Straight(40.0, 0.0, vc);
    r.speed.Hold(o.pause_after_circles_s);
  }
}

Route BuildRoute(const SimulatorOptions& o, double scale) {
  Route r;
  BuildHead(o, &r);
  r.scale = scale;
  r.loop_s0 = r.path.length();
  r.loop_t0 = r.speed.end_time();
  const LoopGeometry g = Geometry(o, scale, PathEnd(r.path));
  // Between laps the car turns from the last edge into the first at the start corner, as
  // sharp as the loop's corners. The corner's tangent is not taken off the straights, so each
  // lap's track lies beside the one before (44 m over at the 30-minute loop's scale): a loop of
  // the same shape on parallel streets, new ground for the roadside field.
  const int laps = std::max(1, o.laps);
  for (int lap = 0; lap < laps; ++lap) {
    const double lap_s0 = r.path.length();
    for (int e = 0; e < kLoopEdges; ++e) {
      const bool last_lap = lap + 1 == laps;
      const bool corner_next = e + 1 < kLoopEdges || !last_lap;
      const Corner& c = e + 1 < kLoopEdges ? g.corner[e + 1] : g.lap_corner;
      const double straight = std::max(0.0, g.straight[e]);
      const double v_out = corner_next ? c.speed : 0.0;
      const double cruise = std::min(kLoop[e].cruise_m_s, o.max_speed_m_s);
      r.path.Straight(straight);
      if (o.light_stops && kLoop[e].light_stop_s > 0) {
        r.speed.Straight(kLightStopAt * straight, 0.0, cruise);
        r.light_t.push_back(r.speed.end_time());
        r.speed.Hold(kLoop[e].light_stop_s);
        r.speed.Straight((1.0 - kLightStopAt) * straight, v_out, cruise);
      } else {
        r.speed.Straight(straight, v_out, cruise);
      }
      if (corner_next) {
        r.path.Hann(c.angle, c.len);
        r.corner_t.push_back(r.speed.end_time() + 0.5 * c.len / c.speed);
        r.speed.HoldDistance(c.len);
      }
    }
    const double lap_len = r.path.length() - lap_s0;
    if (o.hill_grade_deg != 0.0) {
      for (const auto& h : kHills) {
        r.hills.push_back({lap_s0 + (h[0] - 0.5 * h[1]) * lap_len, h[1] * lap_len,
                           h[2] * o.hill_grade_deg * kDeg});
      }
    }
  }
  r.speed.Hold(o.end_rest_s);
  return r;
}

// The loop scale whose drive lasts duration_s (the smallest loop when even that is too long).
Route FitRoute(const SimulatorOptions& o, bool* complete) {
  Route head;
  BuildHead(o, &head);
  const Eigen::Vector2d loop_start = PathEnd(head.path);
  double k_min = 0.2;
  while (!Fits(o, Geometry(o, k_min, loop_start)) && k_min < 1e3) k_min *= 1.02;
  Route r = BuildRoute(o, k_min);
  if (r.speed.end_time() >= o.duration_s) {
    *complete = r.speed.end_time() <= o.duration_s + 1e-9;
    return r;
  }
  double lo = k_min, hi = 2.0 * k_min;
  while (BuildRoute(o, hi).speed.end_time() < o.duration_s && hi < 1e4) hi *= 2.0;
  for (int i = 0; i < 50; ++i) {
    const double m = 0.5 * (lo + hi);
    (BuildRoute(o, m).speed.end_time() < o.duration_s ? lo : hi) = m;
  }
  *complete = true;
  return BuildRoute(o, lo);
}

// ---------------------------------------------------------------- rotations
Eigen::Matrix3d Rx(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).matrix(); }
Eigen::Matrix3d Ry(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).matrix(); }
Eigen::Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); }

int64_t ToNs(double t_s) {
  // Split to keep nanoseconds exact for Unix times near 1.7e9 s.
  const double whole = std::floor(t_s);
  return static_cast<int64_t>(whole) * 1000000000LL +
         static_cast<int64_t>(std::llround((t_s - whole) * 1e9));
}

std::string NoFixGga(double tod_s) {
  char b[96];
  const long long ms = std::llround(tod_s * 1000.0) % 86400000LL;
  std::snprintf(b, sizeof b, "GPGGA,%02lld%02lld%06.3f,,,,,0,00,,,M,,M,,", ms / 3600000,
                (ms / 60000) % 60, (ms % 60000) / 1000.0);
  return WithChecksum(b);
}

std::string VoidRmc(double utc_s) {
  const double tod = std::fmod(utc_s, 86400.0);
  const long long ms = std::llround(tod * 1000.0) % 86400000LL;
  std::time_t tt = static_cast<std::time_t>(std::floor(utc_s));
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char b[96];
  std::snprintf(b, sizeof b, "GPRMC,%02lld%02lld%06.3f,V,,,,,,,%02d%02d%02d,,,N", ms / 3600000,
                (ms / 60000) % 60, (ms % 60000) / 1000.0, tm.tm_mday, tm.tm_mon + 1,
                tm.tm_year % 100);
  return WithChecksum(b);
}

}  // namespace

const char* FixKindName(FixKind k) {
  switch (k) {
    case FixKind::kGood:
      return "good";
    case FixKind::kOutlier:
      return "outlier";
    case FixKind::kHeld:
      return "held";
    case FixKind::kFrozen:
      return "frozen";
    case FixKind::kNoFix:
      return "no_fix";
  }
  return "?";
}

SimulatorOptions NoiseFreeOptions(SimulatorOptions o) {
  o.gyro_noise_deg_s_rthz = 0;
  o.gyro_bias_walk_rad_s_rts = 0;
  o.gyro_vibration_rad_s = 0;
  o.gyro_vibration_per_speed = 0;
  o.gyro_z_vibration_per_speed = 0;
  o.accel_noise_mg_rthz = 0;
  o.accel_bias_walk_m_s2_rts = 0;
  o.vibration_idle_m_s2 = 0;
  o.vibration_per_speed_m_s2 = 0;
  o.mag_noise_gauss = 0;
  o.mag_disturbances = 0;
  o.mag_environment_gauss = 0;
  o.ahrs_yaw_drift_deg_rts = 0;
  o.ahrs_noise_deg = 0;
  o.imu_jitter_s = 0;
  o.imu_drop_probability = 0;
  o.gps_latency_jitter_s = 0;
  o.gps_white_sigma_m = 0;
  o.gps_wander_sigma_m = 0;
  o.hdop_sigma = 0;
  o.gps_outlier_probability = 0;
  o.gps_dropout_start_fraction = -1;
  o.gps_frozen_probability = 0;
  o.gps_static_hold = false;
  o.gps_speed_sigma_m_s = 0;
  return o;
}

Eigen::Vector2d AhrsTiltBiasRad(const SimulatorOptions& o) {
  Eigen::Vector2d b(o.ahrs_pitch_bias_deg * kDeg, o.ahrs_roll_bias_deg * kDeg);
  if (o.ahrs_tilt_from_accel)
    b += Eigen::Vector2d(o.accel_bias_x_m_s2 / o.velocity_scale, -o.accel_bias_y_m_s2) / kGravity;
  return b;
}

SimulatorOptions PlanarOptions(SimulatorOptions o) {
  o.hill_grade_deg = 0;
  o.road_camber_deg = 0;
  o.mount_roll_deg = 0;
  o.mount_pitch_deg = 0;
  o.mount_yaw_deg = 0;
  o.pitch_per_accel_deg = 0;
  o.roll_per_lateral_accel_deg = 0;
  return o;
}

std::string CheckSimulatorOptions(const SimulatorOptions& o) {
  if (!(o.duration_s > 0 && o.duration_s <= 86400)) return "duration must be in (0, 86400] s";
  if (!(o.imu_rate_hz > 0 && o.imu_rate_hz <= 1000)) return "IMU rate must be in (0, 1000] Hz";
  if (!(o.gps_rate_hz > 0 && o.gps_rate_hz <= 20)) return "GPS rate must be in (0, 20] Hz";
  if (o.circles < 0 || o.circles > 50) return "circles must be 0..50";
  if (!(o.circle_radius_m >= 3)) return "circle radius must be at least 3 m";
  if (!(o.circle_speed_m_s > 0)) return "circle speed must be positive";
  if (!(o.max_speed_m_s > 1)) return "max speed must exceed 1 m/s";
  if (!(o.accel_max_m_s2 > 0 && o.brake_max_m_s2 > 0 && o.lateral_accel_max_m_s2 > 0))
    return "acceleration limits must be positive";
  if (!(o.turn_radius_m >= 3)) return "turn radius must be at least 3 m";
  if (!(std::fabs(o.soft_iron.determinant()) > 1e-6)) return "soft iron matrix is singular";
  if (!(o.field_gauss > 0)) return "field strength must be positive";
  if (o.gps_wander_tau_s <= 0) return "GPS wander time constant must be positive";
  if (o.gps_outlier_max_m < o.gps_outlier_min_m) return "GPS outlier max below min";
  if (o.start_rest_s < 0 || o.end_rest_s < 0 || o.pause_after_circles_s < 0)
    return "rest times must not be negative";
  return {};
}

Eigen::Vector2d TruthEnu(const TruthEpoch& e, const LocalFrame& frame) {
  return frame.ToEnu(e.lat_deg, e.lon_deg, 0.0).head<2>();
}

SimulatedDrive Simulate(const SimulatorOptions& o) {
  SimulatedDrive sim;
  sim.options = o;
  SimulationSummary& sum = sim.summary;

  bool complete = false;
  const Route route = FitRoute(o, &complete);
  sum.loop_complete = complete;
  sum.loop_scale = route.scale;
  sum.circles = o.circles;
  sum.loop_start_s = o.start_unix_s + route.loop_t0;

  const LocalFrame frame(o.origin_lat_deg, o.origin_lon_deg, o.origin_alt_m);
  const double dt = 1.0 / o.imu_rate_hz;
  const int n = std::max(1, static_cast<int>(std::llround(o.duration_s * o.imu_rate_hz)) + 1);
  const double sa = o.velocity_scale;

  const Eigen::Matrix3d r_mount =
      Rz(-o.mount_yaw_deg * kDeg) * Ry(o.mount_pitch_deg * kDeg) * Rx(o.mount_roll_deg * kDeg);
  const double dec = o.declination_deg * kDeg, inc = o.inclination_deg * kDeg;
  const Eigen::Vector3d m_ned =
      o.field_gauss *
      Eigen::Vector3d(std::cos(inc) * std::cos(dec), std::cos(inc) * std::sin(dec), std::sin(inc));
  const Eigen::Matrix3d s_inv = o.soft_iron.inverse();

  Rng gyro_rng(o.seed, kGyroStream), accel_rng(o.seed, kAccelStream), mag_rng(o.seed, kMagStream);
  Rng ahrs_rng(o.seed, kAhrsStream), time_rng(o.seed, kImuTimeStream);
  Rng drop_rng(o.seed, kImuDropStream), bias_rng(o.seed, kBiasStream);
  Rng dist_rng(o.seed, kDisturbanceStream), camber_rng(o.seed, kCamberStream);
  Rng env_rng(o.seed, kMagEnvironmentStream);
  const double s_max = route.path.length() + 100.0;
  const SpatialProcess camber(o.road_camber_deg * kDeg, o.road_camber_length_m, s_max, &camber_rng);
  std::vector<SpatialProcess> environment;
  for (int i = 0; i < 3; ++i)
    environment.emplace_back(o.mag_environment_gauss, o.mag_environment_length_m, s_max, &env_rng);

  // Magnetic disturbances: fixed fields in the navigation frame met along the loop.
  struct Disturbance {
    double t_mid, half;
    Eigen::Vector3d field;
  };
  std::vector<Disturbance> disturbances;
  const double loop_len_s =
      std::max(0.0, std::min(o.duration_s, route.speed.end_time()) - route.loop_t0);
  for (int i = 0; i < o.mag_disturbances; ++i) {
    Eigen::Vector3d d(dist_rng.Normal(), dist_rng.Normal(), dist_rng.Normal());
    d *= o.mag_disturbance_gauss / std::max(1e-9, d.norm());
    disturbances.push_back({route.loop_t0 + (i + 1.0) / (o.mag_disturbances + 1.0) * loop_len_s,
                            0.5 * o.mag_disturbance_s, d});
  }

  const double gyro_white = o.gyro_noise_deg_s_rthz * kDeg * std::sqrt(o.imu_rate_hz);
  const double accel_white = o.accel_noise_mg_rthz * 1e-3 * kGravity * std::sqrt(o.imu_rate_hz);
  const double kp = o.pitch_per_accel_deg * kDeg, kr = o.roll_per_lateral_accel_deg * kDeg;
  const Eigen::Vector3d gyro_bias_xy(o.gyro_bias_x_rad_s, o.gyro_bias_y_rad_s, 0.0);
  double bg = o.gyro_bias_z_rad_s, ba = o.accel_bias_x_m_s2, ahrs_drift = 0.0;
  double ahrs_accel = 0.0;  // V_dot low-passed over ahrs_pitch_accel_time_s (the AHRS's pitch)
  double bg_sum = 0, ba_sum = 0;

  sim.truth.resize(n);
  std::vector<LogLine>& lines = sim.drive.lines;
  lines.reserve(n + static_cast<size_t>(3 * o.duration_s * o.gps_rate_hz) + 16);
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  double s_prev = 0.0;
  const int64_t t0_ns = ToNs(o.start_unix_s);

  auto psi_grade = [&](double s, double* psi, double* grade) {
    *psi = route.path.At(s).psi;
    *grade = GradeAt(route.hills, s).grade;
  };

  for (int k = 0; k < n; ++k) {
    const double t_rel = k * dt;
    const SpeedState sp = route.speed.At(t_rel);
    const PathState ps = route.path.At(sp.s);
    const GradeState gs = GradeAt(route.hills, sp.s);
    TruthEpoch& tr = sim.truth[k];
    tr.t_s = o.start_unix_s + t_rel;

    // Position: Simpson over the step of the road-direction vector.
    if (k > 0 && sp.s > s_prev) {
      double p0, g0, p1, g1, p2, g2;
      psi_grade(s_prev, &p0, &g0);
      psi_grade(0.5 * (s_prev + sp.s), &p1, &g1);
      psi_grade(sp.s, &p2, &g2);
      auto dir = [](double psi, double g) {
        return Eigen::Vector3d(std::sin(psi) * std::cos(g), std::cos(psi) * std::cos(g),
                               std::sin(g));
      };
      pos += (sp.s - s_prev) / 6.0 * (dir(p0, g0) + 4.0 * dir(p1, g1) + dir(p2, g2));
    }
    s_prev = sp.s;
    tr.east_m = pos.x();
    tr.north_m = pos.y();
    tr.up_m = pos.z();
    const Eigen::Vector3d geo = frame.ToGeodetic(pos);
    tr.lat_deg = geo.x();
    tr.lon_deg = geo.y();
    tr.alt_m = geo.z();
    tr.distance_m = sp.s;

    // Kinematics of the car.
    const double v = sp.v, vdot = sp.vdot;
    const double psi_dot = ps.kappa * v;
    const double psi_ddot = ps.dkappa_ds * v * v + ps.kappa * vdot;
    const double theta = gs.grade + kp * vdot;
    double camber_slope = 0.0;
    const double phi = camber.At(sp.s, &camber_slope) - kr * psi_dot * v;
    const double theta_dot = gs.dgrade_ds * v + kp * sp.vddot;
    const double phi_dot = camber_slope * v - kr * (psi_ddot * v + psi_dot * vdot);
    const double sth = std::sin(theta), cth = std::cos(theta);
    const double sph = std::sin(phi), cph = std::cos(phi);
    const double p = phi_dot - psi_dot * sth;
    const double q = theta_dot * cph + psi_dot * sph * cth;
    const double r = -theta_dot * sph + psi_dot * cph * cth;
    // The x and y angular accelerations are left out of the lever-arm term: with x_c ~1 m
    // they are below 0.01 m/s^2, and the pitch model's jerk steps would make them spikes.
    const double r_dot = psi_ddot * cph * cth;
    const double xc = o.x_c_m;
    const Eigen::Vector3d f_car(vdot - (q * q + r * r) * xc + kGravity * sth,
                                r * v + r_dot * xc + p * q * xc - kGravity * sph * cth,
                                -q * v + p * r * xc - kGravity * cph * cth);
    const Eigen::Vector3d w_car(p, q, r);
    const Eigen::Matrix3d r_nav_imu = Rz(ps.psi) * Ry(theta) * Rx(phi) * r_mount;

    tr.heading_rad = ps.psi;
    tr.speed_m_s = v;
    tr.accel_m_s2 = vdot;
    tr.yaw_rate_rad_s = psi_dot;
    tr.yaw_accel_rad_s2 = psi_ddot;
    tr.grade_rad = gs.grade;
    tr.pitch_rad = std::asin(std::clamp(-r_nav_imu(2, 0), -1.0, 1.0));
    tr.roll_rad = std::atan2(r_nav_imu(2, 1), r_nav_imu(2, 2));
    tr.rate_rad_s = r_mount.transpose() * w_car;
    tr.force_m_s2 = r_mount.transpose() * f_car;
    Eigen::Vector3d field_nav = m_ned;
    for (int i = 0; i < 3; ++i) field_nav[i] += environment[i].At(sp.s);
    for (const Disturbance& d : disturbances) {
      const double u = (tr.t_s - o.start_unix_s - d.t_mid) / d.half;
      if (std::fabs(u) < 1.0) field_nav += d.field * 0.5 * (1.0 + std::cos(kPi * u));
    }
    tr.mag_gauss = r_nav_imu.transpose() * field_nav;

    // Slow errors.
    ahrs_accel =
        o.ahrs_pitch_accel_time_s > 0
            ? ahrs_accel + (1.0 - std::exp(-dt / o.ahrs_pitch_accel_time_s)) * (vdot - ahrs_accel)
            : vdot;
    if (k > 0) {
      bg += o.gyro_bias_walk_rad_s_rts * std::sqrt(dt) * bias_rng.Normal();
      ba += o.accel_bias_walk_m_s2_rts * std::sqrt(dt) * bias_rng.Normal();
      ahrs_drift += o.ahrs_yaw_drift_deg_rts * kDeg * std::sqrt(dt) * ahrs_rng.Normal();
    }
    tr.gyro_bias_z_rad_s = bg;
    tr.accel_bias_x_m_s2 = ba;
    bg_sum += bg;
    ba_sum += ba;

    // The sample as the VN-100 sends it.
    ImuSample s;
    const double gxy_sigma =
        std::hypot(gyro_white, o.gyro_vibration_rad_s + o.gyro_vibration_per_speed * v);
    const double gz_sigma =
        std::hypot(gyro_white, o.gyro_vibration_rad_s + o.gyro_z_vibration_per_speed * v);
    const double vib = o.vibration_idle_m_s2 + o.vibration_per_speed_m_s2 * v;
    const double ax_sigma = std::hypot(accel_white, vib);
    const double az_sigma = std::hypot(accel_white, 1.2 * vib);
    s.gyro_rad_s = tr.rate_rad_s + gyro_bias_xy + Eigen::Vector3d(0, 0, bg);
    s.gyro_rad_s.x() += gxy_sigma * gyro_rng.Normal();
    s.gyro_rad_s.y() += gxy_sigma * gyro_rng.Normal();
    s.gyro_rad_s.z() += gz_sigma * gyro_rng.Normal();
    s.accel_m_s2 = tr.force_m_s2 + Eigen::Vector3d(0, o.accel_bias_y_m_s2, o.accel_bias_z_m_s2);
    s.accel_m_s2.x() = (tr.force_m_s2.x() + ba) / sa;
    s.accel_m_s2.x() += ax_sigma * accel_rng.Normal();
    s.accel_m_s2.y() += ax_sigma * accel_rng.Normal();
    s.accel_m_s2.z() += az_sigma * accel_rng.Normal();
    s.mag_gauss = s_inv * tr.mag_gauss + o.hard_iron_gauss;
    for (int i = 0; i < 3; ++i) s.mag_gauss[i] += o.mag_noise_gauss * mag_rng.Normal();
    const double ahrs_noise = o.ahrs_noise_deg * kDeg;
    s.yaw_rad = WrapPi(ps.psi + o.ahrs_yaw_offset_deg * kDeg +
                       o.ahrs_yaw_error_amplitude_deg * kDeg * std::sin(ps.psi + 40.0 * kDeg) +
                       ahrs_drift + ahrs_noise * ahrs_rng.Normal());
    // Levelled by its own accelerometer: the x bias as the scaled reading shows it.
    const double tilt_bx = o.ahrs_tilt_from_accel ? ba / sa / kGravity : 0.0;
    const double tilt_by = o.ahrs_tilt_from_accel ? -o.accel_bias_y_m_s2 / kGravity : 0.0;
    s.pitch_rad = tr.pitch_rad + tilt_bx + o.ahrs_pitch_bias_deg * kDeg +
                  o.ahrs_pitch_per_accel_deg * kDeg * ahrs_accel + ahrs_noise * ahrs_rng.Normal();
    s.roll_rad =
        tr.roll_rad + tilt_by + o.ahrs_roll_bias_deg * kDeg + ahrs_noise * ahrs_rng.Normal();
    const double jitter = time_rng.Clipped(o.imu_jitter_s);
    const bool dropped = drop_rng.Uniform() < o.imu_drop_probability;
    tr.sent = !dropped;
    if (dropped) {
      ++sum.imu_dropped;
      continue;
    }
    const int64_t t_ns = t0_ns + std::llround(k * 1e9 / o.imu_rate_hz) + std::llround(jitter * 1e9);
    s.t_s = t_ns * 1e-9;
    sim.drive.imu.push_back(s);
    lines.push_back({t_ns, Stream::kImu, EncodeVnymr(s)});
  }
  sum.imu_samples = static_cast<int>(sim.drive.imu.size());

  // ------------------------------------------------------------ GPS
  Rng gps_rng(o.seed, kGpsErrorStream), defect_rng(o.seed, kGpsDefectStream);
  Rng gtime_rng(o.seed, kGpsTimeStream), hdop_rng(o.seed, kHdopStream);
  GaussMarkov wander_e(o.gps_wander_sigma_m, o.gps_wander_tau_s, &gps_rng);
  GaussMarkov wander_n(o.gps_wander_sigma_m, o.gps_wander_tau_s, &gps_rng);
  GaussMarkov wander_u(o.gps_wander_sigma_m * o.gps_vertical_factor, o.gps_wander_tau_s, &gps_rng);
  GaussMarkov hdop_gm(o.hdop_sigma, 120.0, &hdop_rng);
  const double gdt = 1.0 / o.gps_rate_hz;
  const double t_end = o.start_unix_s + (n - 1) * dt;
  double drop_t0 = kNaN, drop_t1 = kNaN;
  if (o.gps_dropout_start_fraction >= 0 && o.gps_dropout_s > 0) {
    drop_t0 = o.start_unix_s + o.gps_dropout_start_fraction * o.duration_s;
    drop_t1 = drop_t0 + o.gps_dropout_s;
    sum.gps_dropouts_s.push_back({drop_t0, std::min(drop_t1, t_end)});
  }
  std::string last_gga, last_rmc;
  GpsFix last_sent;
  bool have_last = false;
  double last_course = 0.0;
  const int n_fix = static_cast<int>(std::floor((t_end - o.start_unix_s) * o.gps_rate_hz + 1e-9));
  for (int j = 1; j <= n_fix; ++j) {
    const double t_fix = o.start_unix_s + j * gdt;
    if (j > 1) {
      wander_e.Step(gdt);
      wander_n.Step(gdt);
      wander_u.Step(gdt);
      hdop_gm.Step(gdt);
    }
    // Truth at the fix time, between the two IMU epochs around it.
    const double u = (t_fix - o.start_unix_s) / dt;
    const int k0 = std::min(n - 1, static_cast<int>(std::floor(u)));
    const int k1 = std::min(n - 1, k0 + 1);
    const double a = std::clamp(u - k0, 0.0, 1.0);
    const TruthEpoch& e0 = sim.truth[k0];
    const TruthEpoch& e1 = sim.truth[k1];
    auto lerp = [a](double x0, double x1) { return x0 + a * (x1 - x0); };
    const double psi = lerp(e0.heading_rad, e1.heading_rad);
    const double v = lerp(e0.speed_m_s, e1.speed_m_s);
    const double psi_dot = lerp(e0.yaw_rate_rad_s, e1.yaw_rate_rad_s);
    const double cg = std::cos(lerp(e0.grade_rad, e1.grade_rad));
    const double xa = o.gps_antenna_x_m;
    TruthFix tf;
    tf.fix_utc_s = t_fix;
    tf.true_east_m = lerp(e0.east_m, e1.east_m) + xa * std::sin(psi);
    tf.true_north_m = lerp(e0.north_m, e1.north_m) + xa * std::cos(psi);
    const double true_up = lerp(e0.up_m, e1.up_m);
    const double hdop =
        std::round(std::clamp(o.hdop_mean + hdop_gm.value(), 0.6, 5.0) * 10.0) / 10.0;
    tf.hdop = hdop;
    tf.wander_east_m = wander_e.value();
    tf.wander_north_m = wander_n.value();
    double err_e = tf.wander_east_m + o.gps_white_sigma_m * hdop * gps_rng.Normal();
    double err_n = tf.wander_north_m + o.gps_white_sigma_m * hdop * gps_rng.Normal();
    const double err_u =
        wander_u.value() + o.gps_white_sigma_m * o.gps_vertical_factor * hdop * gps_rng.Normal();
    const double ve = v * cg * std::sin(psi) + psi_dot * xa * std::cos(psi) +
                      o.gps_speed_sigma_m_s * gps_rng.Normal();
    const double vn = v * cg * std::cos(psi) - psi_dot * xa * std::sin(psi) +
                      o.gps_speed_sigma_m_s * gps_rng.Normal();
    const bool outlier = defect_rng.Uniform() < o.gps_outlier_probability;
    const double out_mag =
        o.gps_outlier_min_m + (o.gps_outlier_max_m - o.gps_outlier_min_m) * defect_rng.Uniform();
    const double out_dir = 2.0 * kPi * defect_rng.Uniform();
    const bool frozen = defect_rng.Uniform() < o.gps_frozen_probability;
    const double latency = o.gps_latency_s + gtime_rng.Clipped(o.gps_latency_jitter_s);
    tf.receive_s = t_fix + latency;
    const int64_t gga_ns = ToNs(o.start_unix_s) + std::llround((j * gdt + latency) * 1e9);
    const int64_t rmc_ns = gga_ns + 80000000LL;  // the GGA's ~75 bytes at 9600 baud

    if (std::isfinite(drop_t0) && t_fix >= drop_t0 && t_fix < drop_t1) {
      tf.kind = FixKind::kNoFix;
      ++sum.gps_no_fix;
      lines.push_back({gga_ns, Stream::kGps, NoFixGga(std::fmod(t_fix, 86400.0))});
      if (o.gps_rmc) lines.push_back({rmc_ns, Stream::kGps, VoidRmc(t_fix)});
      have_last = false;
      sim.fixes.push_back(tf);
      continue;
    }
    if (frozen && have_last) {
      tf.kind = FixKind::kFrozen;
      ++sum.gps_frozen;
      const Eigen::Vector3d enu = frame.ToEnu(last_sent.lat_deg, last_sent.lon_deg);
      tf.error_east_m = enu.x() - tf.true_east_m;
      tf.error_north_m = enu.y() - tf.true_north_m;
      lines.push_back({gga_ns, Stream::kGps, last_gga});
      if (o.gps_rmc) lines.push_back({rmc_ns, Stream::kGps, last_rmc});
      sim.fixes.push_back(tf);
      continue;
    }
    GpsFix fix;
    fix.t_s = gga_ns * 1e-9;
    fix.utc_s = t_fix;
    fix.time_of_day_s = std::fmod(t_fix, 86400.0);
    fix.fix_quality = o.gps_fix_quality;
    fix.hdop = hdop;
    fix.satellites = static_cast<int>(std::clamp(std::round(13.0 - 3.0 * hdop), 4.0, 12.0));
    double speed = std::hypot(ve, vn);
    double course = std::atan2(ve, vn) / kDeg;
    if (course < 0) course += 360.0;
    Eigen::Vector3d reported;
    if (o.gps_static_hold && have_last && v < 0.3) {
      tf.kind = FixKind::kHeld;
      ++sum.gps_held;
      reported = frame.ToEnu(last_sent.lat_deg, last_sent.lon_deg, last_sent.alt_m);
      speed = 0.0;
      course = last_course;
    } else {
      if (outlier) {
        tf.kind = FixKind::kOutlier;
        ++sum.gps_outliers;
        err_e += out_mag * std::sin(out_dir);
        err_n += out_mag * std::cos(out_dir);
      }
      reported = Eigen::Vector3d(tf.true_east_m + err_e, tf.true_north_m + err_n, true_up + err_u);
      if (speed < 0.5) course = last_course;  // course over ground is noise when standing
    }
    const Eigen::Vector3d geo = frame.ToGeodetic(reported);
    fix.lat_deg = geo.x();
    fix.lon_deg = geo.y();
    fix.alt_m = geo.z();
    fix.speed_m_s = speed;
    fix.course_deg = course;
    tf.error_east_m = reported.x() - tf.true_east_m;
    tf.error_north_m = reported.y() - tf.true_north_m;
    last_course = course;
    last_gga = EncodeGga(fix);
    last_rmc = EncodeRmc(fix);
    lines.push_back({gga_ns, Stream::kGps, last_gga});
    if (o.gps_rmc) lines.push_back({rmc_ns, Stream::kGps, last_rmc});
    if (!o.gps_rmc) fix.speed_m_s = fix.course_deg = kNaN;  // as the log holds it: GGA only
    sim.drive.gps.push_back(fix);
    last_sent = fix;
    have_last = true;
    sim.fixes.push_back(tf);
  }
  sum.gps_fixes = static_cast<int>(sim.fixes.size());
  std::stable_sort(lines.begin(), lines.end(),
                   [](const LogLine& x, const LogLine& y) { return x.t_ns < y.t_ns; });

  // ------------------------------------------------------------ truth summary
  Calibration& c = sim.calibration;
  c.hard_iron_gauss = o.hard_iron_gauss;
  c.soft_iron = o.soft_iron;
  c.heading_offset_deg = o.declination_deg + o.mount_yaw_deg;
  c.gyro_bias_rad_s = bg_sum / n;
  c.accel_bias_m_s2 = ba_sum / n;
  c.velocity_scale = sa;
  c.x_c_m = o.x_c_m;
  c.gps_time_offset_s = o.gps_latency_s;
  c.gps_antenna_x_m = o.gps_antenna_x_m;

  const TruthEpoch& last = sim.truth.back();
  sum.duration_s = last.t_s - sim.truth.front().t_s;
  sum.distance_m = last.distance_m;
  sum.end_to_start_m = std::hypot(last.east_m, last.north_m);
  for (const TruthEpoch& e : sim.truth) {
    sum.max_speed_m_s = std::max(sum.max_speed_m_s, e.speed_m_s);
    sum.max_grade_deg = std::max(sum.max_grade_deg, std::fabs(e.grade_rad) / kDeg);
  }
  const double t_rel_end = (n - 1) * dt;
  for (double t : route.corner_t) sum.loop_turns += t <= t_rel_end;
  for (double t : route.light_t) sum.light_stops += t < t_rel_end;
  sum.stops = route.speed.CountStops(3.0, t_rel_end);

  sim.drive.sources = {"simulate"};
  char origin[160];
  std::snprintf(origin, sizeof origin,
                "navfuse simulate --seed %llu (synthetic drive with known truth)",
                static_cast<unsigned long long>(o.seed));
  sim.drive.origin = {origin};
  sim.drive.mag_units_found = "gauss";
  return sim;
}

Trajectory TruthTrajectory(const SimulatedDrive& sim) {
  Trajectory t;
  t.extra_columns = {"yaw_rate_rad_s",    "yaw_accel_rad_s2", "accel_m_s2", "grade_deg",
                     "pitch_deg",         "roll_deg",         "up_m",       "distance_m",
                     "gyro_bias_z_rad_s", "accel_bias_x_m_s2"};
  const SimulatorOptions& o = sim.options;
  int stride = 1;
  if (o.truth_csv_rate_hz > 0 && o.truth_csv_rate_hz < o.imu_rate_hz)
    stride = std::max(1, static_cast<int>(std::llround(o.imu_rate_hz / o.truth_csv_rate_hz)));
  // Fixed decimals keep the file small and identical across runs.
  auto r6 = [](double x) { return std::round(x * 1e6) / 1e6; };
  auto r4 = [](double x) { return std::round(x * 1e4) / 1e4; };
  for (size_t k = 0; k < sim.truth.size(); k += stride) {
    const TruthEpoch& e = sim.truth[k];
    TrajectoryRow row;
    row.time_s = e.t_s;
    row.lat_deg = e.lat_deg;
    row.lon_deg = e.lon_deg;
    row.east_m = e.east_m;
    row.north_m = e.north_m;
    row.heading_deg = e.heading_rad / kDeg;
    row.speed_m_s = e.speed_m_s;
    row.extra = {r6(e.yaw_rate_rad_s),
                 r6(e.yaw_accel_rad_s2),
                 r6(e.accel_m_s2),
                 r4(e.grade_rad / kDeg),
                 r4(e.pitch_rad / kDeg),
                 r4(e.roll_rad / kDeg),
                 r4(e.up_m),
                 r4(e.distance_m),
                 r6(e.gyro_bias_z_rad_s * 1e3) / 1e3,
                 r6(e.accel_bias_x_m_s2)};
    t.rows.push_back(std::move(row));
  }
  return t;
}

namespace {

nlohmann::json Vec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json NoiseJson(const SimulatorOptions& o) {
  return {
      {"gyro_noise_deg_s_rthz", o.gyro_noise_deg_s_rthz},
      {"gyro_bias_walk_rad_s_rts", o.gyro_bias_walk_rad_s_rts},
      {"gyro_vibration_rad_s", o.gyro_vibration_rad_s},
      {"gyro_vibration_per_speed", o.gyro_vibration_per_speed},
      {"gyro_z_vibration_per_speed", o.gyro_z_vibration_per_speed},
      {"accel_noise_mg_rthz", o.accel_noise_mg_rthz},
      {"accel_bias_walk_m_s2_rts", o.accel_bias_walk_m_s2_rts},
      {"vibration_idle_m_s2", o.vibration_idle_m_s2},
      {"vibration_per_speed_m_s2", o.vibration_per_speed_m_s2},
      {"mag_noise_gauss", o.mag_noise_gauss},
      {"mag_disturbances", o.mag_disturbances},
      {"mag_disturbance_gauss", o.mag_disturbance_gauss},
      {"mag_disturbance_s", o.mag_disturbance_s},
      {"mag_environment_gauss", o.mag_environment_gauss},
      {"mag_environment_length_m", o.mag_environment_length_m},
      {"ahrs_yaw_drift_deg_rts", o.ahrs_yaw_drift_deg_rts},
      {"ahrs_noise_deg", o.ahrs_noise_deg},
      {"imu_jitter_s", o.imu_jitter_s},
      {"imu_drop_probability", o.imu_drop_probability},
      {"gps_latency_jitter_s", o.gps_latency_jitter_s},
      {"gps_white_sigma_m", o.gps_white_sigma_m},
      {"gps_wander_sigma_m", o.gps_wander_sigma_m},
      {"gps_wander_tau_s", o.gps_wander_tau_s},
      {"gps_vertical_factor", o.gps_vertical_factor},
      {"hdop_mean", o.hdop_mean},
      {"hdop_sigma", o.hdop_sigma},
      {"gps_outlier_probability", o.gps_outlier_probability},
      {"gps_outlier_min_m", o.gps_outlier_min_m},
      {"gps_outlier_max_m", o.gps_outlier_max_m},
      {"gps_dropout_start_fraction", o.gps_dropout_start_fraction},
      {"gps_dropout_s", o.gps_dropout_s},
      {"gps_frozen_probability", o.gps_frozen_probability},
      {"gps_static_hold", o.gps_static_hold},
      {"gps_speed_sigma_m_s", o.gps_speed_sigma_m_s},
      {"gyro_white_sigma_rad_s",
       o.gyro_noise_deg_s_rthz * kDeg * std::sqrt(o.imu_rate_hz)},  // per sample
      {"accel_white_sigma_m_s2",
       o.accel_noise_mg_rthz * 1e-3 * kGravity * std::sqrt(o.imu_rate_hz)},
  };
}

nlohmann::json OptionsJson(const SimulatorOptions& o) {
  nlohmann::json soft = nlohmann::json::array();
  for (int r = 0; r < 3; ++r)
    soft.push_back({o.soft_iron(r, 0), o.soft_iron(r, 1), o.soft_iron(r, 2)});
  return {
      {"seed", o.seed},
      {"duration_s", o.duration_s},
      {"laps", o.laps},
      {"start_unix_s", o.start_unix_s},
      {"imu_rate_hz", o.imu_rate_hz},
      {"gps_rate_hz", o.gps_rate_hz},
      {"truth_csv_rate_hz", o.truth_csv_rate_hz},
      {"circles", o.circles},
      {"circle_radius_m", o.circle_radius_m},
      {"circle_speed_m_s", o.circle_speed_m_s},
      {"circles_clockwise", o.circles_clockwise},
      {"start_rest_s", o.start_rest_s},
      {"pause_after_circles_s", o.pause_after_circles_s},
      {"end_rest_s", o.end_rest_s},
      {"max_speed_m_s", o.max_speed_m_s},
      {"accel_max_m_s2", o.accel_max_m_s2},
      {"brake_max_m_s2", o.brake_max_m_s2},
      {"turn_radius_m", o.turn_radius_m},
      {"lateral_accel_max_m_s2", o.lateral_accel_max_m_s2},
      {"light_stops", o.light_stops},
      {"hill_grade_deg", o.hill_grade_deg},
      {"road_camber_deg", o.road_camber_deg},
      {"road_camber_length_m", o.road_camber_length_m},
      {"x_c_m", o.x_c_m},
      {"mount_roll_deg", o.mount_roll_deg},
      {"mount_pitch_deg", o.mount_pitch_deg},
      {"mount_yaw_deg", o.mount_yaw_deg},
      {"pitch_per_accel_deg", o.pitch_per_accel_deg},
      {"roll_per_lateral_accel_deg", o.roll_per_lateral_accel_deg},
      {"gps_antenna_x_m", o.gps_antenna_x_m},
      {"gyro_bias_z_rad_s", o.gyro_bias_z_rad_s},
      {"gyro_bias_x_rad_s", o.gyro_bias_x_rad_s},
      {"gyro_bias_y_rad_s", o.gyro_bias_y_rad_s},
      {"velocity_scale", o.velocity_scale},
      {"accel_bias_x_m_s2", o.accel_bias_x_m_s2},
      {"accel_bias_y_m_s2", o.accel_bias_y_m_s2},
      {"accel_bias_z_m_s2", o.accel_bias_z_m_s2},
      {"hard_iron_gauss", Vec3(o.hard_iron_gauss)},
      {"soft_iron", soft},
      {"ahrs_yaw_offset_deg", o.ahrs_yaw_offset_deg},
      {"ahrs_yaw_error_amplitude_deg", o.ahrs_yaw_error_amplitude_deg},
      {"ahrs_tilt_from_accel", o.ahrs_tilt_from_accel},
      {"ahrs_pitch_bias_deg", o.ahrs_pitch_bias_deg},
      {"ahrs_pitch_per_accel_deg", o.ahrs_pitch_per_accel_deg},
      {"ahrs_pitch_accel_time_s", o.ahrs_pitch_accel_time_s},
      {"ahrs_roll_bias_deg", o.ahrs_roll_bias_deg},
      {"gps_latency_s", o.gps_latency_s},
      {"gps_rmc", o.gps_rmc},
      {"gps_fix_quality", o.gps_fix_quality},
  };
}

}  // namespace

nlohmann::json TruthToJson(const SimulatedDrive& sim, const std::string& trajectory_csv_name) {
  const SimulatorOptions& o = sim.options;
  const SimulationSummary& s = sim.summary;
  nlohmann::json j;
  j["calibration"] = CalibrationToJson(sim.calibration);
  j["trajectory_csv"] = trajectory_csv_name;
  j["origin"] = {{"lat_deg", o.origin_lat_deg},
                 {"lon_deg", o.origin_lon_deg},
                 {"alt_m", o.origin_alt_m},
                 {"note",
                  "ENU origin of the truth trajectory: the drive's start, not the first "
                  "GPS fix; compare positions through lat/lon"}};
  const double inc = o.inclination_deg * kDeg;
  j["earth_field"] = {{"declination_deg", o.declination_deg},
                      {"inclination_deg", o.inclination_deg},
                      {"total_gauss", o.field_gauss},
                      {"horizontal_gauss", o.field_gauss * std::cos(inc)},
                      {"vertical_gauss", o.field_gauss * std::sin(inc)}};
  j["noise"] = NoiseJson(o);
  j["options"] = OptionsJson(o);
  nlohmann::json dropouts = nlohmann::json::array();
  for (const auto& d : s.gps_dropouts_s) dropouts.push_back({d.first, d.second});
  j["gps_dropouts_s"] = dropouts;
  j["drive"] = {{"duration_s", s.duration_s},
                {"distance_m", s.distance_m},
                {"circles", s.circles},
                {"loop_turns", s.loop_turns},
                {"light_stops", s.light_stops},
                {"stops", s.stops},
                {"max_speed_m_s", s.max_speed_m_s},
                {"max_grade_deg", s.max_grade_deg},
                {"loop_scale", s.loop_scale},
                {"loop_complete", s.loop_complete},
                {"loop_start_s", s.loop_start_s},
                {"end_to_start_m", s.end_to_start_m},
                {"imu_samples", s.imu_samples},
                {"imu_dropped", s.imu_dropped},
                {"gps_epochs", s.gps_fixes},
                {"gps_outliers", s.gps_outliers},
                {"gps_frozen", s.gps_frozen},
                {"gps_held", s.gps_held},
                {"gps_no_fix", s.gps_no_fix}};
  j["conventions"] =
      "a_x = (f_x + accel_bias_m_s2) / velocity_scale + noise (f_x = V_dot - w^2 x_c + g sin "
      "theta on a flat, level mount); corrected mag = S (m_raw - b); magnetic heading = psi - D; "
      "gyro_bias_rad_s and accel_bias_m_s2 are means over the drive; a GPS fix received at t "
      "was taken at t - gps_time_offset_s";
  return j;
}

std::string TruthTrajectoryPathFor(const std::string& truth_json_path) {
  std::string base = truth_json_path;
  const size_t slash = base.find_last_of('/');
  const size_t dot = base.find_last_of('.');
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash)) base.erase(dot);
  return base + "_trajectory.csv";
}

Status WriteSimulation(const SimulatedDrive& sim, const std::string& log_path,
                       const std::string& truth_json_path) {
  Status st = WriteDriveLog(sim.drive, log_path);
  if (!st.ok()) return st;
  const std::string csv_path = TruthTrajectoryPathFor(truth_json_path);
  const size_t slash = csv_path.find_last_of('/');
  const std::string csv_name = slash == std::string::npos ? csv_path : csv_path.substr(slash + 1);
  {
    std::ofstream out(truth_json_path, std::ios::binary);
    if (!out) return Status::Error(truth_json_path + ": cannot write");
    out << TruthToJson(sim, csv_name).dump(2) << '\n';
    if (!out) return Status::Error(truth_json_path + ": write failed");
  }
  return WriteTrajectoryCsv(TruthTrajectory(sim), csv_path);
}

}  // namespace navfuse
