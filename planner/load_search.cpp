#include "planner/load_search.h"

#include <cmath>
#include <limits>
#include <map>
#include <sstream>

namespace hcpp::planner {

namespace {

// Loads are searched on a grid of tank_l / kLoadSteps (1 L for the T40's 40 L tank) from
// kLightestShare of the tank: on the measured fields the best load was 70-75 % of the tank and
// 40 % already cost a fifth more flight time than a full tank.
constexpr int kLoadSteps = 40;
constexpr double kLightestShare = 0.3;

std::string minutes(double seconds) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(1);
  s << seconds / 60.0 << " min";
  return s.str();
}

}  // namespace

LoadSearchResult planWithBestLoad(Planner& planner, const PlanningProblem& problem,
                                  const StopCondition& stop,
                                  const std::function<void(const std::string&)>& note) {
  const double tank = problem.settings.uav.tank_l;
  LoadSearchResult best;
  std::map<int, double> flight_s;  // step -> flight time; infinity for an incomplete route
  auto planAt = [&](int step) -> double {
    const auto known = flight_s.find(step);
    if (known != flight_s.end()) return known->second;
    PlanningProblem trial = problem;
    trial.settings.uav.load_l = step == kLoadSteps ? 0.0 : tank * step / kLoadSteps;
    PlanResult result = planner.plan(trial, stop);
    ++best.plans;
    const bool complete = result.status == PlanStatus::Complete;
    const double seconds =
        complete ? result.route.metrics.flight_time_s : std::numeric_limits<double>::infinity();
    flight_s[step] = seconds;
    if (note) {
      std::ostringstream line;
      line << "load search: ";
      if (step == kLoadSteps) {
        line << "a full tank";
      } else {
        line << trial.settings.uav.load_l << " L";
      }
      line << ": " << (complete ? minutes(seconds) : std::string("incomplete"));
      note(line.str());
    }
    // The first plan (the full tank) is kept whatever it is; a lighter load only when it is
    // complete and faster, or as fast with more on board.
    const bool first = best.plans == 1;
    const double best_s = first ? 0.0 : best.plan.route.metrics.flight_time_s;
    const double best_load = best.load_l == 0.0 ? tank : best.load_l;
    if (first || (complete && (seconds < best_s ||
                               (seconds == best_s && trial.settings.uav.load_l > best_load)))) {
      best.plan = std::move(result);
      best.load_l = trial.settings.uav.load_l;
    }
    return seconds;
  };

  planAt(kLoadSteps);
  const bool physical = problem.settings.energy.units == "si";
  // One sortie gains nothing from a lighter load: its flight is the same and a lighter tank could
  // only split it.
  if (!physical || best.plan.status != PlanStatus::Complete ||
      best.plan.route.metrics.sorties <= 1 || stop.shouldStop()) {
    return best;
  }
  // A golden-section search over the grid; the flight time is not exactly unimodal in the load
  // (a sortie more or less moves it by minutes), which only means the search may settle next to
  // the best load, never on a route slower than the full tank's, which stays a candidate.
  int lo = static_cast<int>(std::ceil(kLightestShare * kLoadSteps));
  int hi = kLoadSteps;
  constexpr double kGolden = 0.3819660112501051;  // (3 - sqrt 5) / 2
  while (hi - lo > 2 && !stop.shouldStop()) {
    int a = lo + static_cast<int>(std::lround((hi - lo) * kGolden));
    int b = hi - static_cast<int>(std::lround((hi - lo) * kGolden));
    if (a >= b) b = a + 1;
    if (planAt(a) < planAt(b)) {
      hi = b;
    } else {
      lo = a;
    }
  }
  for (int step = lo; step <= hi && !stop.shouldStop(); ++step) planAt(step);
  return best;
}

}  // namespace hcpp::planner
