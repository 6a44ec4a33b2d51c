// `hcpp compare MAP... -o DIR`: the paper's Table 5 and Figures 5-8. The experiment itself
// (every algorithm on every map over N seeds, runs kept in DIR/runs/ and resumed, the tables and
// the figures' data) is experiment/comparison.h and experiment/tables.h; this command parses the
// options, prints the progress, draws the route pictures and reward plots and writes the tables.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <exception>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <map>
#include <memory>
#include <optional>
#include <ostream>
#include <sstream>

#include "cli/app.h"
#include "cli/exit_codes.h"
#include "cli/interrupt.h"
#include "cli/option_checks.h"
#include "cli/output_folder.h"
#include "cli/settings_tree.h"
#include "cli/task_map_loader.h"
#include "cli/training_support.h"
#include "experiment/comparison.h"
#include "experiment/tables.h"
#include "geo/plot.h"
#include "geo/render.h"
#include "grid/atomic_file.h"
#include "grid/errors.h"
#include "planner/energy_model.h"
#include "planner/planner.h"
#include "planner/rl/agent.h"
#include "solve/solve.h"

namespace fs = std::filesystem;

namespace hcpp::cli {

namespace {

const std::vector<std::string> kDefaultAlgos = {"astar", "ga",       "dqn", "ddqn", "dueling",
                                                "d3qn",  "moe-d3qn", "tsp", "swath"};

struct CompareOptions {
  std::vector<std::string> maps;
  std::string algos;
  int seeds = 3;
  long steps = 0;
  int threads = 1;
  bool only_finished = false;
  std::string init;
  std::string output_dir;
  SettingsOptions settings;
};

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

// "moe-d3qn+beam:8" -> {"moe-d3qn+beam:8", "moe-d3qn", beam 8}; a known planner or a usage
// error.
experiment::AlgoEntry parseAlgoEntry(const std::string& entry,
                                     const std::vector<std::string>& known) {
  const std::size_t plus = entry.find('+');
  experiment::AlgoEntry parsed{entry, entry.substr(0, plus), {}};
  if (plus != std::string::npos) {
    if (!planner::isLearnedPlanner(parsed.planner)) {
      throw CLI::ValidationError("--algos", "'" + entry +
                                                "': a search (+beam:W, +rollout:K) needs a "
                                                "learned algorithm");
    }
    try {
      parsed.search = planner::parseSearch(entry.substr(plus + 1));
    } catch (const InputError& e) {
      throw CLI::ValidationError("--algos", "'" + entry + "': " + e.what());
    }
  }
  if (std::find(known.begin(), known.end(), parsed.planner) == known.end()) {
    std::string names;
    for (const std::string& name : known) names += (names.empty() ? "" : ", ") + name;
    throw CLI::ValidationError("--algos",
                               "'" + entry + "' is not an algorithm; use one of " + names);
  }
  return parsed;
}

// The line "[i/n] map algo seed s: " stays open while its run works; when an error leaves the
// comparison during a run, the line is ended with "failed", so the error's own line, printed by
// main, stands alone.
class OpenRunLine {
 public:
  explicit OpenRunLine(std::ostream& err) : err_(err) {}
  OpenRunLine(const OpenRunLine&) = delete;
  OpenRunLine& operator=(const OpenRunLine&) = delete;
  ~OpenRunLine() {
    if (open_ && std::uncaught_exceptions() > exceptions_) err_ << "failed\n";
  }
  void open() { open_ = true; }
  // Ends the line with `text`.
  void close(const std::string& text) {
    err_ << text;
    open_ = false;
  }
  std::ostream& err() { return err_; }

 private:
  std::ostream& err_;
  bool open_ = false;
  int exceptions_ = std::uncaught_exceptions();
};

// The route picture of each row (its median run) and the reward plot of each map's learned rows.
void drawFigures(const fs::path& out, const grid::TaskMap& map,
                 const experiment::MapResults& results) {
  const std::string map_stem = experiment::mapStem(results.map_path);
  for (const experiment::AlgoRuns& row : results.rows) {
    const experiment::RunRecord& shown = experiment::medianRun(row.runs);
    geo::RenderOptions render;
    render.title = map_stem + ": " + row.algo + " (seed " + std::to_string(shown.route.seed) + ")";
    geo::writePicture((out / (map_stem + "_" + row.algo + ".png")).string(),
                      geo::renderRoute(map, shown.route, render));
  }
  std::vector<geo::PlotSeries> curves;
  for (experiment::RewardCurve& curve : experiment::rewardCurves(results)) {
    geo::PlotSeries series;
    series.name = curve.algo;
    series.emphasised = curve.emphasised;
    series.x = std::move(curve.steps);
    series.y = std::move(curve.rewards);
    curves.push_back(std::move(series));
  }
  if (!curves.empty()) {
    geo::writeLinePlot((out / (map_stem + "_rewards.png")).string(),
                       map_stem + ": episode reward (moving average of 20)", "training step",
                       "reward", curves);
  }
}

}  // namespace

CommandRunner registerCompareCommand(CLI::App& app) {
  auto options = std::make_shared<CompareOptions>();
  CLI::App* cmd = app.add_subcommand(
      "compare", "Run every algorithm on every map over several seeds: table, pictures, curves");
  cmd->add_option("MAP", options->maps, "Task maps (.map or task-map GeoTIFF)")->required();
  cmd->add_option("--algos", options->algos,
                  "Comma-separated algorithms (default: astar,ga,dqn,ddqn,dueling,d3qn,moe-d3qn,"
                  "tsp,swath)");
  cmd->add_option("--seeds", options->seeds, "Seeds 0..N-1 per algorithm and map")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--steps", options->steps,
                  "Training steps per learned run (default training.steps)")
      ->check(positiveNumber());
  cmd->add_flag("--only-finished", options->only_finished,
                "Run nothing: write the tables from the runs already in the output folder (for "
                "comparisons run in parts, e.g. one process per map)");
  cmd->add_option("--init", options->init,
                  "Fine-tune every learned row from this model (general: the shipped one of its "
                  "algorithm) instead of training it from nothing; unless --config or --set say "
                  "otherwise: " +
                      fineTuneDefaultsText() + ", and " + fineTuneEvalText())
      ->type_name("general|MODEL");
  cmd->add_option("--threads", options->threads, "Torch threads")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("-o,--output", options->output_dir, "Output folder (created)")->required();
  addSettingsOptions(*cmd, options->settings);

  return [options](Terminal& terminal) {
    solve::registerAllPlanners();
    AllSettings settings;
    grid::SettingsRegistry registry;
    registerAllSettings(registry, settings);
    loadSettings(withFineTuneDefaults(options->settings, options->init), registry);
    applyStepsOption(options->steps, registry);
    const std::vector<std::string> known = planner::plannerNames();
    std::vector<experiment::AlgoEntry> algos;
    for (const std::string& a :
         options->algos.empty() ? kDefaultAlgos : splitList(options->algos)) {
      algos.push_back(parseAlgoEntry(a, known));
    }
    // --init: the model each learned algorithm starts from, checked before any run.
    std::map<std::string, std::string> init_models;
    if (!options->init.empty()) {
      for (const experiment::AlgoEntry& entry : algos) {
        if (planner::isLearnedPlanner(entry.planner) && !init_models.count(entry.planner)) {
          init_models[entry.planner] = initModelPath(options->init, entry.planner);
        }
      }
      if (init_models.empty()) {
        throw CLI::ValidationError("--init", "no algorithm in --algos trains; list a learned one");
      }
    }
    std::error_code ec;
    if (fs::exists(options->output_dir, ec) && !fs::is_directory(options->output_dir, ec)) {
      throw InputError("-o " + options->output_dir + ": is a file; give a folder");
    }
    // Runs, models and figures are named after the map's file name: two maps of one name
    // would overwrite each other's results (two `hcpp run` folders' taskmap.tif).
    for (std::size_t a = 0; a < options->maps.size(); ++a) {
      for (std::size_t b = a + 1; b < options->maps.size(); ++b) {
        if (experiment::mapStem(options->maps[a]) == experiment::mapStem(options->maps[b])) {
          throw CLI::ValidationError(
              "MAPS", options->maps[a] + " and " + options->maps[b] + " share the name '" +
                          experiment::mapStem(options->maps[a]) +
                          "', which names their runs and figures; copy one under another name");
        }
      }
    }
    std::vector<grid::TaskMap> maps;
    for (const std::string& path : options->maps) {
      maps.push_back(loadTaskMap(path));
      maps.back().validate(path);
      // Settings no flight can have on this map (a tank smaller than one cell's dose): refused
      // before the first run, not in it.
      [[maybe_unused]] const planner::EnergyModel fits(
          settings.planner.energy, settings.planner.uav, maps.back().geo().cell_size);
    }
    const fs::path out(options->output_dir);
    const OutputFolder out_folder(options->output_dir);
    const OutputFolder runs_folder((out / "runs").string());
    const bool any_learned =
        std::any_of(algos.begin(), algos.end(), [](const experiment::AlgoEntry& entry) {
          return planner::isLearnedPlanner(entry.planner);
        });
    // Only learned runs keep models.
    const std::optional<OutputFolder> models_folder =
        any_learned ? std::optional<OutputFolder>((out / "models").string()) : std::nullopt;
    planner::rl::setTorchThreads(options->threads);

    experiment::ComparisonRequest request;
    for (const grid::TaskMap& map : maps) request.maps.push_back(&map);
    request.map_paths = options->maps;
    request.algos = algos;
    request.seeds = options->seeds;
    request.planner = settings.planner;
    request.observation = settings.observation;
    request.rl = settings.rl;
    request.settings_tree = registry.toJson();
    request.output_dir = options->output_dir;
    request.only_finished = options->only_finished;
    request.init_models = init_models;
    if (!init_models.empty()) {
      for (const grid::TaskMap& map : maps) request.eval_every.push_back(fineTuneEvalEvery(map));
    }

    InterruptGuard interrupt_guard;
    const planner::StopCondition stop(&interruptFlag());
    const auto started = std::chrono::steady_clock::now();
    OpenRunLine line(terminal.err);
    experiment::ComparisonCallbacks callbacks;
    // Each training's progress marks count its own tenths from "training 0%".
    auto training_progress =
        std::make_shared<std::function<void(const planner::rl::TrainProgress&)>>();
    callbacks.run_started = [&line, &terminal, training_progress](const experiment::RunKey& k) {
      line.err() << "[" << k.index << "/" << k.total << "] " << k.map_stem << " " << k.algo
                 << " seed " << k.seed << ": ";
      line.open();
      *training_progress = tenthsProgress(terminal.err, false);
    };
    callbacks.run_kept = [&line](const experiment::RunKey&) {
      line.close("kept from an earlier run\n");
    };
    callbacks.run_skipped = [&line](const experiment::RunKey&) {
      line.close("not run (--only-finished)\n");
    };
    callbacks.training_progress = [training_progress](const planner::rl::TrainProgress& p) {
      (*training_progress)(p);
    };
    callbacks.run_finished = [&line](const experiment::RunKey&,
                                     const experiment::RunRecord& record) {
      const grid::RouteMetrics& r = record.route.metrics;
      const grid::Route& route = record.route;
      if (route.status == grid::RouteStatus::Complete) {
        line.err() << r.path_length << " steps, efficiency " << std::setprecision(4)
                   << r.coverage_efficiency << ", complete" << std::defaultfloat;
      } else {
        // An incomplete route's efficiency is no measure of it (plan prints n/a); its coverage
        // and the reason are what the table's reader needs.
        line.err() << r.path_length << " steps, coverage " << std::fixed << std::setprecision(1)
                   << 100.0 * r.coverage_rate << " %, " << grid::routeStatusName(route.status)
                   << std::defaultfloat
                   << (route.status_message.empty() ? "" : ": " + route.status_message);
      }
      line.close("\n");
    };
    callbacks.run_interrupted = [&line](const experiment::RunKey&, bool in_training) {
      line.close(in_training
                     ? " interrupted (its training goes on from its checkpoint in models/)\n"
                     : "interrupted\n");
    };
    const experiment::ComparisonResult result = experiment::runComparison(request, stop, callbacks);

    // Tables: medians and ranges over the seeds that finished.
    for (std::size_t m = 0; m < maps.size(); ++m) drawFigures(out, maps[m], result.maps[m]);
    grid::writeTextAtomically(
        (out / "table.md").string(),
        experiment::compareMarkdown(result.maps, options->seeds,
                                    any_learned ? settings.rl.training.steps : 0,
                                    init_models.empty() ? "" : init_models.begin()->second));
    grid::writeTextAtomically((out / "table.csv").string(), experiment::compareCsv(result.maps));
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    terminal.out << (out / "table.md").string() << ": "
                 << result.visited - (result.interrupted ? 1 : 0) - result.skipped << " of "
                 << result.total << " runs in " << std::fixed << std::setprecision(0) << seconds
                 << " s" << std::defaultfloat
                 << (result.skipped > 0
                         ? " (" + std::to_string(result.skipped) + " not run: --only-finished)"
                         : std::string())
                 << (result.interrupted ? " (interrupted: run again to resume)" : "") << "\n";
    return result.interrupted ? interruptExitCode() : kExitOk;
  };
}

}  // namespace hcpp::cli
