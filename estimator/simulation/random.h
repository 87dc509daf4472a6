// The simulator's random sources: its own uniform and normal draws on std::mt19937_64 (the
// std:: distributions are implementation-defined), a Gauss-Markov process in time and one along
// the road, and a value per street that changes across the turns.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "estimator/common/numeric.h"

namespace navfuse {
namespace simulation {

// std:: distributions are implementation-defined; these are not.
inline uint64_t SplitMix64(uint64_t x) {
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
  SpatialProcess() = default;  // zero everywhere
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

// A value per street along the road: each stretch between turns holds its own draw (sigma), and
// across a turn [start, start + length) the value passes from one to the next as a raised cosine.
// Before the first turn the road is one street (the circles are driven in one place).
class StreetProcess {
 public:
  StreetProcess() = default;  // zero everywhere
  StreetProcess(double sigma, std::vector<std::pair<double, double>> turns, Rng* rng) {
    if (sigma <= 0) return;
    turns_ = std::move(turns);
    for (size_t i = 0; i <= turns_.size(); ++i) x_.push_back(sigma * rng->Normal());
  }
  double At(double s) const {
    if (x_.empty()) return 0.0;
    const auto it =
        std::upper_bound(turns_.begin(), turns_.end(), s,
                         [](double v, const std::pair<double, double>& t) { return v < t.first; });
    const size_t i = static_cast<size_t>(it - turns_.begin());  // turns started by s
    if (i == 0) return x_[0];
    const double u = (s - turns_[i - 1].first) / std::max(1e-9, turns_[i - 1].second);
    if (u >= 1.0) return x_[i];
    return x_[i - 1] + (x_[i] - x_[i - 1]) * 0.5 * (1.0 - std::cos(kPi * u));
  }

 private:
  std::vector<std::pair<double, double>> turns_;
  std::vector<double> x_;  // turns_.size() + 1 streets
};

}  // namespace simulation
}  // namespace navfuse
