#include "experiment/tables.h"

#include <iomanip>
#include <optional>
#include <sstream>

#include "experiment/statistics.h"

namespace hcpp::experiment {

namespace {

// Every column of a row, over its runs.
struct RowStats {
  SeedStats length, efficiency, redundancy, coverage, recharges, energy, violations;
  SeedStats plan_seconds, train_seconds, turns, passes, manoeuvres, transit_over_sprayed;
  SeedStats flight_minutes, sorties;
  std::optional<SeedStats> complete_efficiency;  // none when no run is complete
  int complete = 0;
};

template <typename Field>
SeedStats over(const std::vector<RunRecord>& runs, Field field) {
  std::vector<double> values;
  for (const RunRecord& r : runs) values.push_back(field(r));
  return seedStats(values);
}

RowStats rowStats(const std::vector<RunRecord>& runs) {
  RowStats s;
  s.length = over(runs, [](const RunRecord& r) { return r.route.metrics.path_length; });
  s.efficiency = over(runs, [](const RunRecord& r) { return r.route.metrics.coverage_efficiency; });
  s.redundancy = over(runs, [](const RunRecord& r) { return r.route.metrics.redundancy_rate; });
  s.coverage = over(runs, [](const RunRecord& r) { return r.route.metrics.coverage_rate; });
  s.recharges = over(runs, [](const RunRecord& r) { return r.route.metrics.recharges; });
  s.energy = over(runs, [](const RunRecord& r) { return r.route.metrics.energy_used; });
  s.violations = over(runs, [](const RunRecord& r) { return r.route.metrics.priority_violations; });
  s.plan_seconds = over(runs, [](const RunRecord& r) { return r.route.planning_seconds; });
  s.train_seconds = over(runs, [](const RunRecord& r) { return r.train_seconds; });
  s.turns = over(runs, [](const RunRecord& r) { return r.route.metrics.turns; });
  s.passes = over(runs, [](const RunRecord& r) { return r.route.metrics.passes; });
  s.manoeuvres = over(runs, [](const RunRecord& r) { return r.route.metrics.manoeuvres; });
  s.transit_over_sprayed =
      over(runs, [](const RunRecord& r) { return r.route.metrics.transit_over_sprayed; });
  s.flight_minutes =
      over(runs, [](const RunRecord& r) { return r.route.metrics.flight_time_s / 60.0; });
  s.sorties = over(runs, [](const RunRecord& r) { return r.route.metrics.sorties; });
  std::vector<double> complete_efficiencies;
  for (const RunRecord& r : runs) {
    if (r.route.status != grid::RouteStatus::Complete) continue;
    ++s.complete;
    complete_efficiencies.push_back(r.route.metrics.coverage_efficiency);
  }
  if (!complete_efficiencies.empty()) s.complete_efficiency = seedStats(complete_efficiencies);
  return s;
}

}  // namespace

std::string compareMarkdown(const std::vector<MapResults>& maps, int seeds, long training_steps,
                            const std::string& init_model) {
  std::ostringstream md;
  md << "# hcpp compare\n\n"
     << "Median [range] over the seeds run of 0.." << seeds - 1
     << " (the complete column counts them) per algorithm";
  if (training_steps > 0) {
    md << "; learned algorithms "
       << (init_model.empty() ? "trained" : "fine-tuned from `" + init_model + "`") << " for "
       << training_steps << " steps each";
  }
  md << "; coverage efficiency over the complete runs only (an incomplete route's is no measure "
        "of it). Rows marked (paper) are the paper's figures on its own maps.\n";
  for (const MapResults& map : maps) {
    md << "\n## " << map.map_path << "\n\n"
       << "No complete route on this map has fewer than " << map.min_moves
       << " moves, so no complete route's coverage efficiency exceeds " << std::fixed
       << std::setprecision(4) << map.max_efficiency << std::defaultfloat
       << " (recharge trips not counted; see `hcpp info`).\n\n";
    // A map no planner covers (a field under `--preset paper`'s battery, say): the bound above is
    // of routes that do not exist here, so say why the first run stopped.
    const AlgoRuns* stopped = nullptr;
    bool any_complete = false;
    for (const AlgoRuns& row : map.rows) {
      if (!stopped && !row.runs.empty()) stopped = &row;
      for (const RunRecord& r : row.runs) {
        any_complete = any_complete || r.route.status == grid::RouteStatus::Complete;
      }
    }
    if (stopped && !any_complete) {
      const grid::Route& route = stopped->runs.front().route;
      md << "**No run on this map is complete.** " << stopped->algo << " seed " << route.seed
         << ": "
         << (route.status_message.empty() ? std::string(grid::routeStatusName(route.status))
                                          : route.status_message)
         << ".\n\n";
    }
    md << "| algorithm | complete | path length | coverage efficiency | redundancy | coverage "
          "| recharges | energy | priority violations | plan time (s) | training time (s) "
          "| turns (U-turn once) | heading changes | passes | transit over sprayed "
          "| flight time (min) | sorties |\n"
       << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const AlgoRuns& row : map.rows) {
      const RowStats s = rowStats(row.runs);
      md << "| " << row.algo << " | " << s.complete << "/" << row.runs.size() << " | "
         << statText(s.length, 0) << " | "
         << (s.complete_efficiency ? statText(*s.complete_efficiency, 4) : "n/a") << " | "
         << statText(s.redundancy, 2, 100.0, " %") << " | " << statText(s.coverage, 1, 100.0, " %")
         << " | " << statText(s.recharges, 0) << " | " << statText(s.energy, 1) << " | "
         << statText(s.violations, 0) << " | " << statText(s.plan_seconds, 3) << " | "
         << statText(s.train_seconds, 1) << " | " << statText(s.manoeuvres, 0) << " | "
         << statText(s.turns, 0) << " | " << statText(s.passes, 0) << " | "
         << statText(s.transit_over_sprayed, 2, 100.0, " %") << " | "
         << statText(s.flight_minutes, 1) << " | " << statText(s.sorties, 0) << " |\n";
    }
    md << paperRows(mapStem(map.map_path));
  }
  return md.str();
}

std::string compareCsv(const std::vector<MapResults>& maps) {
  std::ostringstream csv;
  csv << "map,algorithm,seeds,path_length,path_length_min,path_length_max,coverage_efficiency,"
         "coverage_efficiency_min,coverage_efficiency_max,redundancy_rate,coverage_rate,"
         "recharges,energy,priority_violations,complete_runs,plan_seconds,train_seconds,"
         "heading_changes,"
         "passes,transit_over_sprayed,manoeuvres,flight_time_min,sorties\n";
  for (const MapResults& map : maps) {
    for (const AlgoRuns& row : map.rows) {
      const RowStats s = rowStats(row.runs);
      csv << map.map_path << "," << row.algo << "," << row.runs.size() << "," << s.length.median
          << "," << s.length.min << "," << s.length.max << "," << s.efficiency.median << ","
          << s.efficiency.min << "," << s.efficiency.max << "," << s.redundancy.median << ","
          << s.coverage.median << "," << s.recharges.median << "," << s.energy.median << ","
          << s.violations.median << "," << s.complete << "," << s.plan_seconds.median << ","
          << s.train_seconds.median << "," << s.turns.median << "," << s.passes.median << ","
          << s.transit_over_sprayed.median << "," << s.manoeuvres.median << ","
          << s.flight_minutes.median << "," << s.sorties.median << "\n";
    }
  }
  return csv.str();
}

std::string paperRows(const std::string& map_stem) {
  if (map_stem == "two_level") {
    return "| moe-d3qn (paper) | - | - | 0.8378 | 3.23 % | - | - | - | - | - | - | - | - | - | - | "
           "- |\n"
           "| astar (paper) | - | - | - | 41.94 % | - | - | - | - | - | - | - | - | - | - | - |\n"
           "| ga (paper) | - | - | - | 38.71 % | - | - | - | - | - | - | - | - | - | - | - |\n";
  }
  if (map_stem == "three_level") {
    return "| moe-d3qn (paper) | - | - | 0.8261 | 5.26 % | - | - | - | - | - | - | - | - | - | - | "
           "- |\n";
  }
  return "";
}

const RunRecord& medianRun(const std::vector<RunRecord>& runs) {
  const SeedStats length =
      over(runs, [](const RunRecord& r) { return r.route.metrics.path_length; });
  for (const RunRecord& r : runs) {
    if (r.route.metrics.path_length == static_cast<int>(length.median)) return r;
  }
  return runs.front();
}

std::vector<RewardCurve> rewardCurves(const MapResults& map) {
  // Over 20 episodes, like the paper's Figures 7-8.
  constexpr std::size_t kWindow = 20;
  std::vector<RewardCurve> curves;
  for (const AlgoRuns& row : map.rows) {
    if (row.runs.empty() || row.runs.front().curve_steps.empty()) continue;
    const RunRecord& first = row.runs.front();
    RewardCurve curve;
    curve.algo = row.algo;
    curve.emphasised = row.algo == "moe-d3qn";
    curve.steps = first.curve_steps;
    curve.rewards = movingAverage(first.curve_rewards, kWindow);
    curves.push_back(std::move(curve));
  }
  return curves;
}

}  // namespace hcpp::experiment
