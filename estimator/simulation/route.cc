#include "estimator/simulation/route.h"

#include <Eigen/Core>

namespace navfuse {
namespace simulation {
namespace {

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

}  // namespace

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

namespace {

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

}  // namespace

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

}  // namespace simulation
}  // namespace navfuse
