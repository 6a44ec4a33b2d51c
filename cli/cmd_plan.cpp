// `hcpp plan MAP [--algo swath|tsp|astar|ga|...] -o route.json`: plan a route and print its
// metrics. swath (straight passes, field scale) is the default; tsp optimises the step count.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <ostream>

#include "cli/app.h"
#include "cli/exit_codes.h"
#include "cli/interrupt.h"
#include "cli/option_checks.h"
#include "cli/route_summary.h"
#include "cli/settings_tree.h"
#include "cli/task_map_loader.h"
#include "grid/atomic_file.h"
#include "grid/errors.h"
#include "grid/route.h"
#include "planner/energy_model.h"
#include "planner/planner.h"
#include "planner/rl/agent.h"
#include "planner/rl/model_file.h"
#include "planner/rl/rl_settings.h"
#include "solve/solve.h"

namespace hcpp::cli {

namespace {

// The largest map `hcpp plan` accepts (docs/benchmarks.md, "Swath planner": field scale): swath
// plans 10 M task cells in about 4 minutes and 3.5 GB, and route.json is then about 3 GB.
constexpr int kMaxPlanTaskCells = 10000000;

struct PlanOptions {
  std::string map_path;
  std::string algo = "swath";
  std::uint64_t seed = 0;
  std::string output;
  double time_limit_s = 0;
  std::string model;  // learned algorithms
  bool repair = false;
  std::string search = "greedy";
  bool allow_incomplete = false;
  std::string device = "cpu";
  SettingsOptions settings;
};

}  // namespace

CommandRunner registerPlanCommand(CLI::App& app) {
  auto options = std::make_shared<PlanOptions>();
  solve::registerAllPlanners();  // before --algo's check lists the planner names
  CLI::App* cmd = app.add_subcommand("plan", "Plan a coverage route on a task map");
  cmd->add_option("MAP", options->map_path, "Task map (.map or task-map GeoTIFF)")->required();
  cmd->add_option("--algo", options->algo, "Planner")
      ->check(CLI::IsMember(planner::plannerNames()))
      ->capture_default_str();
  cmd->add_option("--seed", options->seed, "Random seed (GA, energy noise)")
      ->check(nonNegativeNumber())  // "-1" would wrap to 2^64-1 silently
      ->capture_default_str();
  cmd->add_option("-o,--output", options->output, "Route file to write (route.json)")->required();
  cmd->add_option("--time-limit", options->time_limit_s,
                  "Stop planning after this many seconds (0: no limit)")
      ->check(nonNegativeNumber())
      ->check([](const std::string& text) {
        const double v = std::strtod(text.c_str(), nullptr);
        return std::isfinite(v) && v < 1e9 ? std::string() : "give a number of seconds";
      });
  cmd->add_option("--model", options->model,
                  "Trained model (hcpp train) for a learned algorithm: dqn, ddqn, dueling, d3qn, "
                  "moe-d3qn");
  cmd->add_flag("--repair", options->repair,
                "Learned algorithms: finish an incomplete greedy route with tsp");
  cmd->add_option("--search", options->search, kSearchHelp)->capture_default_str();
  cmd->add_flag("--allow-incomplete", options->allow_incomplete,
                "Exit 0 even when the route leaves task cells uncovered (it is still written)");
  cmd->add_option("--device", options->device, "Learned algorithms: cpu or cuda")
      ->check(CLI::IsMember({"cpu", "cuda"}))
      ->capture_default_str();
  addSettingsOptions(*cmd, options->settings);
  return [options](Terminal& terminal) -> int {
    const bool learned = planner::isLearnedPlanner(options->algo);
    // Without --model, the shipped general model where there is one (moe-d3qn).
    std::string model = options->model;
    if (learned && model.empty()) {
      model = planner::rl::shippedModelPath(planner::rl::parseAlgorithm(options->algo));
    }
    if (learned && model.empty()) {
      throw CLI::ValidationError("--model", "--algo " + options->algo +
                                                " needs --model MODEL (train one with hcpp train)");
    }
    if (!learned && (!options->model.empty() || options->repair || options->search != "greedy")) {
      throw CLI::ValidationError("--model/--repair/--search",
                                 "only for learned algorithms, not " + options->algo);
    }
    solve::SolveRequest request;
    request.algorithm = options->algo;
    request.options.model_path = model;
    request.options.repair = options->repair;
    request.options.device = options->device;
    try {
      const planner::PlanSearch search = planner::parseSearch(options->search);
      request.options.beam_width = search.beam_width;
      request.options.rollout_candidates = search.rollout_candidates;
    } catch (const InputError& e) {
      throw CLI::ValidationError(e.what());
    }
    AllSettings settings;
    grid::SettingsRegistry registry;
    registerAllSettings(registry, settings);
    loadSettings(options->settings, registry);
    refuseToOverwrite(options->output, {options->map_path, options->settings.config_file});
    checkOutputPath(options->output, "-o");
    const grid::TaskMap map = loadTaskMap(options->map_path);
    map.validate(options->map_path);
    if (map.taskCellCount() > kMaxPlanTaskCells) {
      throw InputError(options->map_path + " has " + std::to_string(map.taskCellCount()) +
                       " task cells; hcpp plan takes maps of at most " +
                       std::to_string(kMaxPlanTaskCells) +
                       " (about 4 minutes, 3.5 GB and a 3 GB route.json at that size); split "
                       "the field into blocks (hcpp taskmap --aoi) and plan each");
    }

    const std::string swath_warning = planner::swathMismatchWarning(
        settings.planner.energy, settings.planner.uav, map.geo().cell_size);
    if (!swath_warning.empty()) terminal.err << "hcpp plan: warning: " << swath_warning << "\n";
    const std::string unused = ignoredInPaperUnitsNote(options->settings, settings.planner);
    if (!unused.empty()) terminal.err << "hcpp plan: note: " << unused << "\n";

    request.map = &map;
    request.map_path = options->map_path;
    request.settings = settings.planner;
    request.settings_tree = registry.toJson();
    request.seed = options->seed;
    request.route_path = options->output;
    request.progress = [&terminal](const std::string& note) {
      terminal.err << "hcpp plan: " << note << "\n";
    };
    InterruptGuard interrupt_guard;
    const planner::StopCondition stop =
        options->time_limit_s > 0
            ? planner::StopCondition(
                  std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                      std::chrono::duration<double>(options->time_limit_s)),
                  &interruptFlag())
            : planner::StopCondition(&interruptFlag());
    // One state per call: a second torch thread only adds overhead.
    if (learned) planner::rl::setTorchThreads(1);
    const solve::SolveResult solved = solve::solve(request, stop);
    if (solved.interrupted) {
      // A route cut short by Ctrl-C is no plan: nothing is written.
      terminal.err << "hcpp plan: interrupted; no route written\n";
      return interruptExitCode();
    }
    const grid::Route& route = solved.plan.route;
    terminal.out << options->output << ": " << options->algo << " route on " << options->map_path
                 << "\n";
    printRouteMetrics(terminal.out, route);
    const std::string load_hint = partialLoadHint(route, settings.planner);
    if (!load_hint.empty()) terminal.err << "hcpp plan: note: " << load_hint << "\n";
    if (route.status != grid::RouteStatus::Complete) {
      terminal.err << "hcpp plan: " << incompleteRouteMessage(route)
                   << (options->allow_incomplete ? " (allowed by --allow-incomplete)" : "")
                   << "\n";
    }
    if (!solve::routeAccepted(route, options->allow_incomplete)) return kExitPlanning;
    return kExitOk;
  };
}

}  // namespace hcpp::cli
