// `hcpp plan MAP --algo astar|ga|tsp -o route.json`: plan a route and print its metrics.
#include <CLI/CLI.hpp>

#include <iomanip>
#include <memory>
#include <ostream>

#include "cli/app.h"
#include "cli/exit_codes.h"
#include "cli/interrupt.h"
#include "cli/route_summary.h"
#include "cli/settings_tree.h"
#include "cli/task_map_loader.h"
#include "grid/atomic_file.h"
#include "grid/errors.h"
#include "grid/route.h"
#include "planner/planner.h"
#include "planner/rl/agent.h"
#include "planner/rl/learned_planner.h"
#include "planner/validator.h"

namespace hcpp::cli {

namespace {

struct PlanOptions {
  std::string map_path;
  std::string algo = "tsp";
  std::uint64_t seed = 0;
  std::string output;
  double time_limit_s = 0;
  std::string model;  // learned algorithms
  bool repair = false;
  std::string device = "cpu";
  SettingsOptions settings;
};

}  // namespace

void printRouteMetrics(std::ostream& out, const grid::Route& route) {
  const grid::RouteMetrics& m = route.metrics;
  out << std::fixed << std::setprecision(4);
  out << "  status               " << grid::routeStatusName(route.status);
  if (!route.status_message.empty()) out << " (" << route.status_message << ")";
  out << "\n";
  out << "  path length          " << m.path_length << " steps (lower bound " << m.task_cells
      << ", gap " << m.lower_bound_gap << ")\n";
  out << "  covered              " << m.covered << " / " << m.task_cells << " task cells\n";
  out << "  coverage efficiency  " << m.coverage_efficiency << "\n";
  out << "  redundancy rate      " << std::setprecision(2) << 100.0 * m.redundancy_rate << " % ("
      << m.repeats << " repeated visits)\n";
  out << "  coverage rate        " << 100.0 * m.coverage_rate << " %\n";
  out << "  recharges            " << m.recharges << "\n";
  out << "  energy used          " << m.energy_used << "\n";
  out << "  distance             " << std::setprecision(1) << m.distance_m << " m\n";
  out << "  priority violations  " << m.priority_violations << "\n";
  out << "  planning time        " << std::setprecision(3) << route.planning_seconds << " s\n";
  out << std::defaultfloat;
}

CommandRunner registerPlanCommand(CLI::App& app) {
  auto options = std::make_shared<PlanOptions>();
  planner::rl::registerLearnedPlanners();  // before --algo's check lists the planner names
  CLI::App* cmd = app.add_subcommand("plan", "Plan a coverage route on a task map");
  cmd->add_option("MAP", options->map_path, "Task map (.map or task-map GeoTIFF)")->required();
  cmd->add_option("--algo", options->algo, "Planner")
      ->check(CLI::IsMember(planner::plannerNames()))
      ->capture_default_str();
  cmd->add_option("--seed", options->seed, "Random seed (GA, energy noise)")->capture_default_str();
  cmd->add_option("-o,--output", options->output, "Route file to write (route.json)")->required();
  cmd->add_option("--time-limit", options->time_limit_s,
                  "Stop planning after this many seconds (0: no limit)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--model", options->model,
                  "Trained model (hcpp train) for a learned algorithm: dqn, ddqn, dueling, d3qn, "
                  "moe-d3qn");
  cmd->add_flag("--repair", options->repair,
                "Learned algorithms: finish an incomplete greedy route with tsp");
  cmd->add_option("--device", options->device, "Learned algorithms: cpu or cuda")
      ->check(CLI::IsMember({"cpu", "cuda"}))
      ->capture_default_str();
  addSettingsOptions(*cmd, options->settings);
  return [options](Terminal& terminal) {
    const bool learned = planner::rl::isLearnedAlgorithm(options->algo);
    if (learned && options->model.empty()) {
      throw CLI::ValidationError("--model", "--algo " + options->algo +
                                                " needs --model MODEL (train one with hcpp train)");
    }
    if (!learned && (!options->model.empty() || options->repair)) {
      throw CLI::ValidationError("--model/--repair",
                                 "only for learned algorithms, not " + options->algo);
    }
    AllSettings settings;
    grid::SettingsRegistry registry;
    registerAllSettings(registry, settings);
    loadSettings(options->settings, registry);
    refuseToOverwrite(options->output, options->map_path);
    if (!options->settings.config_file.empty()) {
      refuseToOverwrite(options->output, options->settings.config_file);
    }
    const grid::TaskMap map = loadTaskMap(options->map_path);
    map.validate(options->map_path);

    planner::PlanningProblem problem;
    problem.map = &map;
    problem.settings = settings.planner;
    problem.seed = options->seed;
    problem.map_path = options->map_path;
    InterruptGuard interrupt_guard;
    const planner::StopCondition stop =
        options->time_limit_s > 0
            ? planner::StopCondition(
                  std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                      std::chrono::duration<double>(options->time_limit_s)),
                  &interruptFlag())
            : planner::StopCondition(&interruptFlag());
    std::unique_ptr<planner::Planner> chosen;
    if (learned) {
      planner::rl::setTorchThreads(1);  // one state per call: a second thread only adds overhead
      planner::rl::LearnedPlanOptions learned_options;
      learned_options.model_path = options->model;
      learned_options.repair = options->repair;
      learned_options.device = options->device;
      chosen = planner::rl::makeLearnedPlanner(options->algo, learned_options);
    } else {
      chosen = planner::makePlanner(options->algo);
    }
    planner::PlanResult result = chosen->plan(problem, stop);
    result.route.settings = registry.toJson();

    const planner::ValidationReport report =
        planner::validateRoute(map, result.route, settings.planner);
    if (!report.ok()) {
      throw PlanningError(options->algo + " produced an invalid route: " + report.problems.front());
    }
    grid::writeRouteFile(options->output, result.route);
    terminal.out << options->output << ": " << options->algo << " route on " << options->map_path
                 << "\n";
    printRouteMetrics(terminal.out, result.route);
    if (!result.route.unreachable.empty()) {
      terminal.err << "hcpp plan: " << result.route.unreachable.size()
                   << " task cells are unreachable (walled off by obstacles or beyond battery "
                      "range), e.g. (row "
                   << result.route.unreachable.front().row << ", col "
                   << result.route.unreachable.front().col << ")\n";
    }
    if (result.status == planner::PlanStatus::Failed) {
      terminal.err << "hcpp plan: planning failed: " << result.message << "\n";
      return kExitPlanning;
    }
    return kExitOk;
  };
}

}  // namespace hcpp::cli
