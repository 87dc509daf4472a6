// Wall time of a job's named steps, in the order they ran: summary.json solver.steps says
// where every run's time went.
#pragma once

#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace navfuse {

struct StepTime {
  // "read", "solve.smoother", ...: a dot marks a step inside another; the steps inside one may
  // run in parallel (then theirs add up to more than its time).
  std::string step;
  double seconds = 0;
};

class StepTimes {
 public:
  using Clock = std::chrono::steady_clock;

  // Appends step with the wall seconds since start.
  void Add(const std::string& step, Clock::time_point start) {
    steps_.push_back({step, std::chrono::duration<double>(Clock::now() - start).count()});
  }
  void Add(const std::string& step, double seconds) { steps_.push_back({step, seconds}); }
  // Appends inner's steps as prefix.step.
  void AddAll(const std::string& prefix, const StepTimes& inner) {
    for (const StepTime& s : inner.steps_) steps_.push_back({prefix + "." + s.step, s.seconds});
  }
  const std::vector<StepTime>& steps() const { return steps_; }

 private:
  std::vector<StepTime> steps_;
};

}  // namespace navfuse
