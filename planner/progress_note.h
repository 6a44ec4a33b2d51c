#pragma once
// Throttled one-line progress notes for planners that can take long (PlanningProblem::progress):
// nothing in the first second, then at most one note a second. The text is only built when a
// note goes out.
#include <chrono>
#include <functional>
#include <string>

namespace hcpp::planner {

class ProgressNote {
 public:
  explicit ProgressNote(const std::function<void(const std::string&)>& sink)
      : sink_(sink), started_(std::chrono::steady_clock::now()), last_(started_) {}
  void note(const std::function<std::string()>& text) {
    if (!sink_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - started_ < std::chrono::seconds(1) || now - last_ < std::chrono::seconds(1)) return;
    last_ = now;
    sink_(text());
  }

 private:
  const std::function<void(const std::string&)>& sink_;
  std::chrono::steady_clock::time_point started_, last_;
};

}  // namespace hcpp::planner
