#include "planner/load_search.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <utility>

#include "grid/errors.h"
#include "planner/energy_model.h"

namespace hcpp::planner {

namespace {

// Loads are searched on a grid of tank_l / kLoadSteps (1 L for the T40's 40 L tank) from
// kLightestShare of the tank: on the measured fields the best load was 45-75 % of the tank.
constexpr int kLoadSteps = 40;
constexpr double kLightestShare = 0.3;

// What the search minimises: cells left uncovered first (a lighter load reaches further, so
// it can complete a field a full tank cannot), then the flight time.
struct Score {
  int uncovered = std::numeric_limits<int>::max();
  double flight_s = std::numeric_limits<double>::infinity();
  bool operator<(const Score& o) const {
    return uncovered != o.uncovered ? uncovered < o.uncovered : flight_s < o.flight_s;
  }
  bool operator==(const Score& o) const {
    return uncovered == o.uncovered && flight_s == o.flight_s;
  }
};

Score scoreOf(const PlanResult& r) {
  if (r.status == PlanStatus::Failed) return {};
  const grid::RouteMetrics& m = r.route.metrics;
  return {m.task_cells - m.covered, m.flight_time_s};
}

std::string minutes(double seconds) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(1);
  s << seconds / 60.0 << " min";
  return s.str();
}

std::string litres(double l) {
  std::ostringstream s;
  s << l << " L";
  return s.str();
}

}  // namespace

void checkLoadSearchSettings(const UavSettings& uav) {
  if (uav.auto_load && uav.load_l > 0) {
    throw InputError("uav.auto_load chooses uav.load_l, and uav.load_l is set too (" +
                     litres(uav.load_l) + "): leave uav.load_l at 0 or turn uav.auto_load off");
  }
}

LoadSearchResult planWithBestLoad(Planner& planner, const PlanningProblem& problem,
                                  const StopCondition& stop,
                                  const std::function<void(const std::string&)>& note) {
  const auto started = std::chrono::steady_clock::now();
  const UavSettings& uav = problem.settings.uav;
  checkLoadSearchSettings(uav);
  LoadSearchResult best;
  const bool physical = problem.settings.energy.units == "si";
  if (!physical) {  // the paper's per-cell units carry no litres to choose
    best.plan = planner.plan(problem, stop);
    best.plans = 1;
    return best;
  }
  const double tank = uav.tank_l;
  // Below what spraying one cell takes no load can spray anything (the energy model refuses it).
  const double dose = EnergyModel(problem.settings.energy, uav, problem.map->geo().cell_size)
                          .litresToSpray(grid::Move::NE, false);
  Score best_score;
  std::map<int, Score> scores;  // grid step -> score
  // The probes are planned with the full tank's kept variant (swath flies up to 27 variants
  // of a small map in each plan); the load found is planned once more in full at the end.
  std::optional<PlannerSettings> probe_settings;
  int best_step = kLoadSteps;
  // every_variant: plan `step` with the problem's own settings, whatever was planned there.
  auto planAt = [&](int step, bool every_variant = false) -> Score {
    const auto known = scores.find(step);
    if (!every_variant && known != scores.end()) return known->second;
    PlanningProblem trial = problem;
    if (probe_settings && !every_variant) trial.settings = *probe_settings;
    trial.settings.uav.load_l = step == kLoadSteps ? 0.0 : tank * step / kLoadSteps;
    PlanResult result = planner.plan(trial, stop);
    ++best.plans;
    // A plan the stop cut short says nothing about its load: it is kept only if it is the
    // first (the full tank's, which the planner returns however far it got).
    const bool cut = stop.shouldStop();
    const Score score = cut && best.plans > 1 ? Score{} : scoreOf(result);
    if (!every_variant) scores[step] = score;
    // A plan the stop cut short (its variants not all flown) is not reported as the load's.
    if (note && !cut) {
      std::ostringstream line;
      line << "load search: "
           << (step == kLoadSteps ? std::string("a full tank") : litres(trial.settings.uav.load_l))
           << (every_variant ? " with every variant" : "") << ": "
           << (result.status == PlanStatus::Complete
                   ? minutes(score.flight_s)
                   : "incomplete, " + std::to_string(result.route.metrics.covered) + " of " +
                         std::to_string(result.route.metrics.task_cells) + " cells");
      note(line.str());
    }
    // Ties keep the heavier load (the first planned is the full tank).
    const double on_board = step == kLoadSteps ? tank : trial.settings.uav.load_l;
    const double best_on_board = best.load_l > 0 ? best.load_l : tank;
    if (best.plans == 1 || score < best_score ||
        (score == best_score && on_board > best_on_board)) {
      best.plan = std::move(result);
      best.load_l = trial.settings.uav.load_l;
      best_score = score;
      best_step = step;
    }
    return score;
  };

  planAt(kLoadSteps);
  probe_settings = best.plan.kept_variant;
  const int lightest = static_cast<int>(
      std::ceil(std::max(kLightestShare * kLoadSteps, dose / tank * kLoadSteps) - 1e-9));
  const bool one_sortie =
      best.plan.status == PlanStatus::Complete && best.plan.route.metrics.sorties <= 1;
  if (one_sortie || lightest >= kLoadSteps || stop.shouldStop()) {
    if (note && one_sortie) note("load search: one sortie covers the field; a full tank kept");
    if (note && !one_sortie && lightest >= kLoadSteps && !stop.shouldStop()) {
      note("load search: one cell's dose needs most of the tank; a full tank kept");
    }
  } else {
    // A golden-section search over the grid. The flight time is not exactly unimodal in the
    // load (a sortie more or less moves it by minutes), so the search may settle next to the
    // best load, never on a route worse than the full tank's, which stays a candidate.
    int lo = lightest;
    int hi = kLoadSteps;
    constexpr double kGolden = 0.3819660112501051;  // (3 - sqrt 5) / 2
    while (hi - lo > 2 && !stop.shouldStop()) {
      const int a = lo + static_cast<int>(std::lround((hi - lo) * kGolden));
      int b = hi - static_cast<int>(std::lround((hi - lo) * kGolden));
      if (a >= b) b = a + 1;
      const Score fa = planAt(a);
      const Score fb = planAt(b);
      if (fa < fb || (fa == fb && fa.uncovered > 0)) {  // both short of the field: go lighter
        hi = b;
      } else {
        lo = a;
      }
    }
    for (int step = lo; step <= hi && !stop.shouldStop(); ++step) planAt(step);
    // The chosen load with every variant: kept when it is better still.
    if (probe_settings && best_step != kLoadSteps && !stop.shouldStop()) planAt(best_step, true);
  }
  // (A deadline once passed stays passed, so this also covers a plan the stop cut short.)
  if (note && !one_sortie && stop.shouldStop() && !stop.cancelled()) {
    note("load search: stopped by the time limit after " + std::to_string(best.plans) +
         (best.plans == 1 ? " plan" : " plans") + "; the best route so far is kept");
  }
  best.plan.route.planning_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return best;
}

}  // namespace hcpp::planner
