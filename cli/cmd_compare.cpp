// `hcpp compare MAP... -o DIR`: the paper's Table 5 and Figures 5-8. Every algorithm (classical
// planners plan; learned ones train, then plan greedily) on every map over N seeds; a table of
// medians and ranges, one route picture per algorithm and map, one reward-curve plot per map.
// Each finished run is kept in DIR/runs/ and reused by the one resume rule (solve/resume_book.h),
// so an interrupted comparison resumes where it stopped. Every run is the one solve pipeline
// (solve/solve.h), after training for a learned algorithm.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <map>
#include <memory>
#include <ostream>
#include <sstream>

#include "cli/app.h"
#include "cli/option_checks.h"
#include "cli/output_folder.h"
#include "cli/exit_codes.h"
#include "cli/interrupt.h"
#include "cli/settings_tree.h"
#include "cli/task_map_loader.h"
#include "cli/training_support.h"
#include "geo/plot.h"
#include "geo/render.h"
#include "grid/atomic_file.h"
#include "grid/errors.h"
#include "planner/coverage_bound.h"
#include "planner/energy_model.h"
#include "planner/planner.h"
#include "planner/rl/agent.h"
#include "planner/rl/trainer.h"
#include "solve/resume_book.h"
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
  std::string output_dir;
  SettingsOptions settings;
};

// One (map, algorithm, seed) run, as stored in DIR/runs/.
struct RunRecord {
  grid::Route route;  // its settings hold the training budget (training.steps) too
  double train_seconds = 0;
  std::vector<double> curve_steps;    // training step at the end of each episode
  std::vector<double> curve_rewards;  // that episode's reward
};

std::string stem(const std::string& path) {
  return fs::path(path).stem().string();
}

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

nlohmann::json recordToJson(const RunRecord& r) {
  return {{"route", grid::routeToJson(r.route)},
          {"train_seconds", r.train_seconds},
          {"curve_steps", r.curve_steps},
          {"curve_rewards", r.curve_rewards}};
}

RunRecord recordFromJson(const nlohmann::json& j, const std::string& source) {
  RunRecord r;
  r.route = grid::routeFromJson(j.at("route"), source);
  r.train_seconds = j.value("train_seconds", 0.0);
  r.curve_steps = j.value("curve_steps", std::vector<double>{});
  r.curve_rewards = j.value("curve_rewards", std::vector<double>{});
  return r;
}

struct Stat {
  double median = 0, low = 0, high = 0;
};

Stat statOf(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  Stat s;
  if (values.empty()) return s;
  const std::size_t n = values.size();
  s.median = n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  s.low = values.front();
  s.high = values.back();
  return s;
}

std::string statText(const Stat& s, int precision, double scale = 1.0, const char* unit = "") {
  std::ostringstream out;
  out << std::fixed << std::setprecision(precision) << s.median * scale << unit;
  if (s.high > s.low) {
    out << " [" << s.low * scale << "-" << s.high * scale << "]";
  }
  return out.str();
}

// "moe-d3qn+beam:8" -> {"moe-d3qn", 8}: a learned algorithm planned with a beam search. It plans
// with the model of the plain entry's run (listed before it: same map, seed, settings and
// budget), so one training serves both rows.
struct AlgoEntry {
  std::string planner;
  int beam_width = 0;
};

AlgoEntry parseAlgoEntry(const std::string& entry) {
  const std::size_t plus = entry.find('+');
  if (plus == std::string::npos) return {entry, 0};
  AlgoEntry parsed{entry.substr(0, plus), 0};
  if (!planner::isLearnedPlanner(parsed.planner)) {
    throw CLI::ValidationError("--algos", "'" + entry + "': a search (+beam:W) needs a learned "
                                          "algorithm");
  }
  try {
    parsed.beam_width = planner::parseSearch(entry.substr(plus + 1));
  } catch (const InputError& e) {
    throw CLI::ValidationError("--algos", "'" + entry + "': " + e.what());
  }
  return parsed;
}

// The paper's own figures (section 5 and Table 3 prose), on its maps, not ours.
std::string paperRows(const std::string& map_stem) {
  if (map_stem == "two_level") {
    return "| moe-d3qn (paper) | - | - | 0.8378 | 3.23 % | - | - | - | - | - | - | - | - | - |\n"
           "| astar (paper) | - | - | - | 41.94 % | - | - | - | - | - | - | - | - | - |\n"
           "| ga (paper) | - | - | - | 38.71 % | - | - | - | - | - | - | - | - | - |\n";
  }
  if (map_stem == "three_level") {
    return "| moe-d3qn (paper) | - | - | 0.8261 | 5.26 % | - | - | - | - | - | - | - | - | - |\n";
  }
  return "";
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
    loadSettings(options->settings, registry);
    applyStepsOption(options->steps, registry);
    const std::vector<std::string> algos =
        options->algos.empty() ? kDefaultAlgos : splitList(options->algos);
    const std::vector<std::string> known = planner::plannerNames();
    for (const std::string& a : algos) {
      if (std::find(known.begin(), known.end(), parseAlgoEntry(a).planner) == known.end()) {
        throw CLI::ValidationError("--algos", "'" + a + "' is not an algorithm");
      }
    }
    std::error_code ec;
    if (fs::exists(options->output_dir, ec) && !fs::is_directory(options->output_dir, ec)) {
      throw InputError("-o " + options->output_dir + ": is a file; give a folder");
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
    const OutputFolder models_folder((out / "models").string());
    planner::rl::setTorchThreads(options->threads);

    // The one resume rule (solve/resume_book.h); processes that share the folder share the book.
    const solve::ResumeBook book((out / "runs" / "run_state.json").string());
    InterruptGuard interrupt_guard;
    const planner::StopCondition stop(&interruptFlag());
    const int total = static_cast<int>(maps.size() * algos.size()) * options->seeds;
    int done = 0;
    bool interrupted = false;
    // records[map][algo] = one per seed
    std::vector<std::map<std::string, std::vector<RunRecord>>> records(maps.size());
    const auto started = std::chrono::steady_clock::now();
    for (std::size_t m = 0; m < maps.size() && !interrupted; ++m) {
      const std::string& map_path = options->maps[m];
      for (const std::string& algo : algos) {
        for (int seed = 0; seed < options->seeds && !interrupted; ++seed) {
          ++done;
          const std::string tag = stem(map_path) + "__" + algo + "__s" + std::to_string(seed);
          const fs::path run_file = out / "runs" / (tag + ".json");
          terminal.err << "[" << done << "/" << total << "] " << stem(map_path) << " " << algo
                       << " seed " << seed << ": ";
          const ProgressLineOnError end_line(terminal.err);
          const AlgoEntry entry = parseAlgoEntry(algo);
          const std::string model_path =
              (out / "models" /
               (stem(map_path) + "__" + entry.planner + "__s" + std::to_string(seed) + ".pt"))
                  .string();
          solve::SolveRequest request;
          request.map = &maps[m];
          request.map_path = map_path;
          request.algorithm = entry.planner;
          request.settings = settings.planner;
          request.settings_tree = registry.toJson();
          request.seed = static_cast<std::uint64_t>(seed);
          if (planner::isLearnedPlanner(entry.planner)) {
            request.options.model_path = model_path;
            request.options.beam_width = entry.beam_width;
          }
          // Only a run of the same map, settings (the budget, training.steps, among them) and
          // seed, and for a learned one with no newer model, stands in for this one.
          const nlohmann::json signature = solve::solveSignature(request);
          if (book.upToDate(tag, signature, {request.options.model_path}, {run_file.string()})) {
            RunRecord kept = recordFromJson(
                nlohmann::json::parse(grid::readTextFile(run_file.string())), run_file.string());
            terminal.err << "kept from an earlier run\n";
            records[m][algo].push_back(std::move(kept));
            continue;
          }
          if (options->only_finished) {
            terminal.err << "not run (--only-finished)\n";
            continue;
          }
          RunRecord record;
          if (planner::isLearnedPlanner(entry.planner)) {
            if (entry.beam_width == 0) {
              const planner::rl::TrainRequest train_request =
                  makeTrainRequest(settings, &maps[m], map_path, entry.planner,
                                   static_cast<std::uint64_t>(seed), 0, model_path);
              planner::rl::TrainCallbacks callbacks;
              callbacks.progress = tenthsProgress(terminal.err, false);
              callbacks.episode = [&record](const planner::rl::EpisodeRecord& e) {
                record.curve_steps.push_back(static_cast<double>(e.end_step));
                record.curve_rewards.push_back(e.reward);
              };
              const planner::rl::TrainResult trained =
                  planner::rl::train(train_request, stop, callbacks);
              record.train_seconds = trained.total_seconds;
              if (trained.interrupted) {
                interrupted = true;
                terminal.err << " interrupted\n";
                break;
              }
            } else if (!fs::exists(model_path, ec)) {
              // The plain entry's run of this seed, listed before this one, wrote the model.
              throw InputError(model_path + ": no model of " + entry.planner + " for " + algo +
                               "; list " + entry.planner + " before it in --algos");
            }
          }
          solve::SolveResult solved = solve::solve(request, stop);
          if (solved.interrupted) {
            interrupted = true;
            terminal.err << "interrupted\n";
            break;
          }
          record.route = std::move(solved.plan.route);
          grid::writeTextAtomically(run_file.string(), recordToJson(record).dump() + "\n");
          book.done(tag, signature);
          const grid::RouteMetrics& r = record.route.metrics;
          terminal.err << record.route.metrics.path_length << " steps, efficiency "
                       << std::setprecision(4) << r.coverage_efficiency << ", "
                       << grid::routeStatusName(record.route.status) << std::defaultfloat << "\n";
          records[m][algo].push_back(std::move(record));
        }
        if (interrupted) break;
      }
    }

    // Tables: medians and ranges over the seeds that finished.
    std::ostringstream md, csv;
    md << "# hcpp compare\n\n"
       << "Median [range] over the seeds run of 0.." << options->seeds - 1
       << " (the complete column counts them) per algorithm; learned algorithms trained for "
       << settings.rl.training.steps
       << " steps each. Rows marked (paper) are the paper's figures on its own maps.\n";
    csv << "map,algorithm,seeds,path_length,path_length_min,path_length_max,coverage_efficiency,"
           "coverage_efficiency_min,coverage_efficiency_max,redundancy_rate,coverage_rate,"
           "recharges,energy,priority_violations,complete_runs,plan_seconds,train_seconds,turns,"
           "passes,transit_over_sprayed,manoeuvres\n";
    for (std::size_t m = 0; m < maps.size(); ++m) {
      const std::string map_stem = stem(options->maps[m]);
      const planner::CoverageBound bound = planner::coverageBound(maps[m]);
      md << "\n## " << options->maps[m] << "\n\n"
         << "No complete route on this map has fewer than " << bound.min_moves
         << " moves, so no complete route's coverage efficiency exceeds " << std::fixed
         << std::setprecision(4) << bound.maxEfficiency() << std::defaultfloat
         << " (recharge trips not counted; see `hcpp info`).\n\n"
         << "| algorithm | complete | path length | coverage efficiency | redundancy | coverage "
            "| recharges | energy | priority violations | plan time (s) | training time (s) "
            "| turns (U-turn once) | heading changes | passes | transit over sprayed |\n"
         << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
      std::vector<geo::PlotSeries> curves;
      for (const std::string& algo : algos) {
        const auto found = records[m].find(algo);
        if (found == records[m].end() || found->second.empty()) continue;
        const std::vector<RunRecord>& runs = found->second;
        auto collect = [&](auto field) {
          std::vector<double> v;
          for (const RunRecord& r : runs) v.push_back(field(r));
          return statOf(v);
        };
        const Stat length = collect([](const RunRecord& r) { return r.route.metrics.path_length; });
        const Stat eff =
            collect([](const RunRecord& r) { return r.route.metrics.coverage_efficiency; });
        const Stat red =
            collect([](const RunRecord& r) { return r.route.metrics.redundancy_rate; });
        const Stat cov = collect([](const RunRecord& r) { return r.route.metrics.coverage_rate; });
        const Stat rech = collect([](const RunRecord& r) { return r.route.metrics.recharges; });
        const Stat energy = collect([](const RunRecord& r) { return r.route.metrics.energy_used; });
        const Stat viol =
            collect([](const RunRecord& r) { return r.route.metrics.priority_violations; });
        const Stat plan_s = collect([](const RunRecord& r) { return r.route.planning_seconds; });
        const Stat train_s = collect([](const RunRecord& r) { return r.train_seconds; });
        const Stat turns = collect([](const RunRecord& r) { return r.route.metrics.turns; });
        const Stat passes = collect([](const RunRecord& r) { return r.route.metrics.passes; });
        const Stat manoeuvres =
            collect([](const RunRecord& r) { return r.route.metrics.manoeuvres; });
        const Stat over =
            collect([](const RunRecord& r) { return r.route.metrics.transit_over_sprayed; });
        int complete = 0;
        for (const RunRecord& r : runs) complete += r.route.status == grid::RouteStatus::Complete;
        md << "| " << algo << " | " << complete << "/" << runs.size() << " | "
           << statText(length, 0) << " | " << statText(eff, 4) << " | "
           << statText(red, 2, 100.0, " %") << " | " << statText(cov, 1, 100.0, " %") << " | "
           << statText(rech, 0) << " | " << statText(energy, 1) << " | " << statText(viol, 0)
           << " | " << statText(plan_s, 3) << " | " << statText(train_s, 1) << " | "
           << statText(manoeuvres, 0) << " | " << statText(turns, 0) << " | "
           << statText(passes, 0) << " | "
           << statText(over, 2, 100.0, " %") << " |\n";
        csv << options->maps[m] << "," << algo << "," << runs.size() << "," << length.median << ","
            << length.low << "," << length.high << "," << eff.median << "," << eff.low << ","
            << eff.high << "," << red.median << "," << cov.median << "," << rech.median << ","
            << energy.median << "," << viol.median << "," << complete << "," << plan_s.median << ","
            << train_s.median << "," << turns.median << "," << passes.median << "," << over.median
            << "," << manoeuvres.median << "\n";

        // The picture shows the run whose path length is the median (the first such seed).
        const RunRecord* shown = &runs.front();
        for (const RunRecord& r : runs) {
          if (r.route.metrics.path_length == static_cast<int>(length.median)) {
            shown = &r;
            break;
          }
        }
        geo::RenderOptions render;
        render.title = map_stem + ": " + algo + " (seed " + std::to_string(shown->route.seed) + ")";
        geo::writePng((out / (map_stem + "_" + algo + ".png")).string(),
                      geo::renderRoute(maps[m], shown->route, render));
        if (!runs.front().curve_steps.empty()) {
          // Seed 0's curve as a moving average over 20 episodes, like the paper's Figures 7-8.
          const RunRecord& r = runs.front();
          geo::PlotSeries series;
          series.name = algo;
          series.emphasised = algo == "moe-d3qn";
          double window_sum = 0;
          for (std::size_t i = 0; i < r.curve_rewards.size(); ++i) {
            window_sum += r.curve_rewards[i];
            if (i >= 20) window_sum -= r.curve_rewards[i - 20];
            series.x.push_back(r.curve_steps[i]);
            series.y.push_back(window_sum / static_cast<double>(std::min<std::size_t>(i + 1, 20)));
          }
          curves.push_back(std::move(series));
        }
      }
      md << paperRows(map_stem);
      if (!curves.empty()) {
        geo::writeLinePlot((out / (map_stem + "_rewards.png")).string(),
                           map_stem + ": episode reward (moving average of 20)", "training step",
                           "reward", curves);
      }
    }
    grid::writeTextAtomically((out / "table.md").string(), md.str());
    grid::writeTextAtomically((out / "table.csv").string(), csv.str());
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    terminal.out << (out / "table.md").string() << ": " << done - (interrupted ? 1 : 0) << " of "
                 << total << " runs in " << std::fixed << std::setprecision(0) << seconds << " s"
                 << std::defaultfloat << (interrupted ? " (interrupted: run again to resume)" : "")
                 << "\n";
    return kExitOk;
  };
}

}  // namespace hcpp::cli
