// `hcpp train MAP --algo moe-d3qn -o MODEL`: train a learned planner, with a progress bar,
// checkpoints, Ctrl-C and --resume, a per-episode CSV and a reward-curve PNG.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <iomanip>
#include <memory>
#include <ostream>
#include <sstream>

#include "cli/app.h"
#include "cli/exit_codes.h"
#include "cli/generator_options.h"
#include "cli/interrupt.h"
#include "cli/option_checks.h"
#include "cli/settings_tree.h"
#include "cli/task_map_loader.h"
#include "cli/training_support.h"
#include "geo/plot.h"
#include "grid/atomic_file.h"
#include "grid/errors.h"
#include "planner/rl/agent.h"
#include "planner/rl/model_file.h"
#include "planner/rl/rl_settings.h"
#include "planner/rl/trainer.h"

namespace hcpp::cli {

namespace {

struct TrainOptions {
  std::string map_path;
  bool generated = false;
  GeneratorCliOptions generator;
  int validation_maps = 16;
  int demo_maps = 200;
  bool field_like = false;
  std::string algo = "moe-d3qn";
  long steps = 0;
  std::uint64_t seed = 0;
  std::string output;
  std::string log;
  std::string diagnostics;
  int diagnostics_every = 100;
  std::string resume;
  std::string init;
  std::string checkpoint;
  int threads = 1;
  std::string device = "cpu";
  int eval_every = 2000;
  bool quiet = false;
  SettingsOptions settings;
};

std::string clock(double seconds) {
  const long s = static_cast<long>(seconds + 0.5);
  std::ostringstream out;
  out << s / 60 << ":" << std::setw(2) << std::setfill('0') << s % 60;
  return out.str();
}

std::string csvText(const std::vector<planner::rl::EpisodeRecord>& history) {
  std::ostringstream out;
  out << "episode,end_step,reward,steps,path_length,coverage,efficiency,redundancy,epsilon,tau,"
         "loss,expert_entropy,termination\n";
  out << std::setprecision(6);
  for (const auto& r : history) {
    out << r.episode << "," << r.end_step << "," << r.reward << "," << r.steps << ","
        << r.path_length << "," << r.coverage << "," << r.efficiency << "," << r.redundancy << ","
        << r.epsilon << "," << r.tau << "," << r.loss << "," << r.expert_entropy << ","
        << r.termination << "\n";
  }
  return out.str();
}

// One row per diagnostics window; the gate columns are there for MoE-D3QN only and the gradient
// columns name the network's parameter groups, so the header follows the first record.
std::string diagnosticsCsv(const std::vector<planner::rl::DiagnosticRecord>& records) {
  std::ostringstream out;
  out << "step,updates,epsilon,tau,loss,td_abs,q_mean,q_abs_max,target_mean,grad_norm,"
         "gate_entropy,jump_share";
  const std::size_t experts = records.empty() ? 0 : records.front().usage.size();
  for (std::size_t e = 0; e < experts; ++e) out << ",usage_" << e;
  if (!records.empty()) {
    for (const auto& [group, norm] : records.front().grad_groups) out << ",grad_" << group;
  }
  out << "\n" << std::setprecision(6);
  for (const auto& d : records) {
    out << d.step << "," << d.updates << "," << d.epsilon << "," << d.tau << "," << d.loss << ","
        << d.td_abs << "," << d.q_mean << "," << d.q_abs_max << "," << d.target_mean << ","
        << d.grad_norm << "," << d.gate_entropy << "," << d.jump_share;
    for (std::size_t e = 0; e < experts; ++e) out << "," << (e < d.usage.size() ? d.usage[e] : 0);
    for (const auto& [group, norm] : d.grad_groups) out << "," << norm;
    out << "\n";
  }
  return out.str();
}

std::string plotPath(const std::string& log) {
  const std::size_t dot = log.rfind('.');
  const std::size_t slash = log.rfind('/');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  return (has_ext ? log.substr(0, dot) : log) + ".png";
}

void writeRewardPlot(const std::string& path, const std::string& title,
                     const std::vector<planner::rl::EpisodeRecord>& history) {
  geo::PlotSeries raw{"episode reward", {}, {}, false};
  geo::PlotSeries average{"moving average (20)", {}, {}, true};
  double sum = 0;
  for (std::size_t i = 0; i < history.size(); ++i) {
    raw.x.push_back(double(history[i].end_step));
    raw.y.push_back(history[i].reward);
    sum += history[i].reward;
    if (i >= 20) sum -= history[i - 20].reward;
    average.x.push_back(double(history[i].end_step));
    average.y.push_back(sum / double(std::min<std::size_t>(i + 1, 20)));
  }
  geo::writeLinePlot(path, title, "training steps", "episode reward", {raw, average});
}

}  // namespace

CommandRunner registerTrainCommand(CLI::App& app) {
  auto options = std::make_shared<TrainOptions>();
  CLI::App* cmd = app.add_subcommand("train", "Train a learned planner (MoE-D3QN, DQN family)");
  cmd->add_option("MAP", options->map_path,
                  "Task map (.map or task-map GeoTIFF); or --generated for a general model");
  cmd->add_flag("--generated", options->generated,
                "Train one general model on a stream of generated paper-like maps (episode e "
                "flies the map of seed 1000000 + e; the map options are generate's), evaluated "
                "on --validation-maps others; needs --set observation.mode=general");
  addGeneratorOptions(*cmd, options->generator);
  cmd->add_flag("--field-like", options->field_like,
                "--generated: every other map is a patch of a field (8-24 cells a side, every "
                "cell a task cell but a headland strip; generate --solid) in cells of "
                "uav.swath_m, flown with the physical UAV (energy.units si), so the model also "
                "serves the windows of a real field");
  cmd->add_option("--validation-maps", options->validation_maps,
                  "--generated: maps (seeds 500000...) every greedy evaluation flies")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--demo-maps", options->demo_maps,
                  "--generated with training.demo_share > 0: maps whose tsp tours are the "
                  "demonstrations")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--algo", options->algo, "Algorithm")
      ->check(CLI::IsMember(planner::rl::algorithmNames()))
      ->capture_default_str();
  cmd->add_option("--steps", options->steps,
                  "Environment steps (default: training.steps, 60000, or 10000 with --init; of "
                  "the checkpoint when resuming)")
      ->check(positiveNumber());
  cmd->add_option("--seed", options->seed, "Random seed")
      ->check(nonNegativeNumber())  // "-1" would wrap to 2^64-1 silently
      ->capture_default_str();
  cmd->add_option("-o,--output", options->output, "Model file to write")->required();
  cmd->add_option("--log", options->log,
                  "Per-episode CSV (a reward-curve PNG is written beside it)");
  cmd->add_option("--diagnostics", options->diagnostics,
                  "CSV of what learning looks like inside, one row per --diagnostics-every "
                  "updates: Q scale, TD error, gradient norms per part, gate entropy and expert "
                  "usage, recharge jumps");
  cmd->add_option("--diagnostics-every", options->diagnostics_every,
                  "Gradient updates per --diagnostics row")
      ->check(positiveNumber())
      ->capture_default_str();
  cmd->add_option("--resume", options->resume, "Continue from this checkpoint");
  cmd->add_option("--init", options->init,
                  "Start from this model's weights instead of fresh ones (fine-tuning); "
                  "'general' is the shipped general model (models/moe-d3qn-general.pt). "
                  "Fine-tuning defaults, before --config and --set: " +
                      fineTuneDefaultsText());
  cmd->add_option("--checkpoint", options->checkpoint,
                  "Checkpoint file (default: MODEL.ckpt), written every training.checkpoint_every "
                  "steps and on Ctrl-C");
  cmd->add_option("--threads", options->threads, "Torch threads")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("--device", options->device, "cpu or cuda")
      ->check(CLI::IsMember({"cpu", "cuda"}))
      ->capture_default_str();
  cmd->add_option("--eval-every", options->eval_every,
                  "Steps between greedy evaluations (with --init on a map up to 24 cells a "
                  "side: 500); the best evaluated policy is saved (0: save the last policy)")
      ->check(nonNegativeNumber())
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", options->quiet, "No progress bar");
  addSettingsOptions(*cmd, options->settings);
  return [options, cmd](Terminal& terminal) {
    if (options->generated == !options->map_path.empty()) {
      throw CLI::ValidationError("MAP", "give a task map or --generated, not both or neither");
    }
    if (!options->generated) {
      for (const char* name :
           {"--size", "--levels", "--task-cells", "--stations", "--extra-fields", "--obstacles",
            "--random-start", "--validation-maps", "--demo-maps", "--field-like"}) {
        if (cmd->count(name) > 0) {
          throw CLI::ValidationError(name, "only applies with --generated");
        }
      }
    }
    planner::rl::MapStream stream;
    if (options->generated) {
      stream.generator = generatorOptions(options->generator);
      stream.validation_maps = options->validation_maps;
      stream.demo_maps = options->demo_maps;
    }
    AllSettings settings;
    grid::SettingsRegistry registry;
    registerAllSettings(registry, settings);
    loadSettings(withFineTuneDefaults(options->settings, options->init), registry);
    if (options->field_like) {
      // Dense blocks like a real field's windows, in its units: the swath's cell size.
      planner::MapGeneratorOptions& f = stream.alternate_generator;
      f.min_size = 8;
      f.max_size = 24;
      f.solid = true;
      f.max_obstacles = 3;
      f.min_stations = f.max_stations = 1;
      f.cell_size = settings.planner.uav.swath_m;
      stream.alternate = true;
      stream.alternate_units = "si";
    }
    for (const auto& [out, option] :
         {std::pair{&options->output, "-o"}, std::pair{&options->log, "--log"},
          std::pair{&options->diagnostics, "--diagnostics"},
          std::pair{&options->checkpoint, "--checkpoint"}}) {
      refuseToOverwrite(*out, {options->map_path, options->init}, option);
    }
    // Before training, not after it: a wrong folder must not cost a training run.
    checkOutputPath(options->output, "-o");
    if (!options->log.empty()) checkOutputPath(options->log, "--log");
    if (!options->diagnostics.empty()) checkOutputPath(options->diagnostics, "--diagnostics");
    checkOutputPath(options->checkpoint.empty() ? options->output + ".ckpt" : options->checkpoint,
                    "--checkpoint");
    std::unique_ptr<grid::TaskMap> map;
    if (!options->generated) {
      map = std::make_unique<grid::TaskMap>(loadTaskMap(options->map_path));
      map->validate(options->map_path);
    }
    planner::rl::setTorchThreads(options->threads);

    planner::rl::TrainRequest request =
        makeTrainRequest(settings, map.get(), options->map_path, options->algo, options->seed,
                         options->steps, options->output);
    if (options->generated) request.stream = &stream;
    const std::string trained_on = options->generated ? "generated maps" : options->map_path;
    request.device = options->device;
    request.checkpoint_path =
        options->checkpoint.empty() ? options->output + ".ckpt" : options->checkpoint;
    request.resume_path = options->resume;
    if (!options->init.empty() && !options->resume.empty()) {
      throw CLI::ValidationError("--init", "a resumed training keeps its own weights; drop --init");
    }
    request.init_path = initModelPath(options->init, options->algo);
    if (options->init == "general") refuseToOverwrite(options->output, {request.init_path}, "-o");
    request.eval_every = options->eval_every;
    if (!options->init.empty() && map && cmd->count("--eval-every") == 0) {
      request.eval_every = fineTuneEvalEvery(*map);
    }
    if (!options->diagnostics.empty()) request.diagnostics_every = options->diagnostics_every;

    planner::rl::TrainCallbacks callbacks;
    std::ostream& err = terminal.err;
    if (!options->quiet) {
      callbacks.progress = [&err, demo_planner = settings.rl.training.demo_planner](
                               const planner::rl::TrainProgress& p) {
        if (p.pretrain_total > 0) {
          err << "\rpre-training on the " << demo_planner
              << " demonstrations: " << p.pretrain_updates << "/" << p.pretrain_total
              << " updates   " << std::flush;
          return;
        }
        const int width = 24;
        const int filled = p.total > 0 ? int(width * double(p.step) / p.total) : 0;
        err << "\r[" << std::string(filled, '#') << std::string(width - filled, '.') << "] "
            << p.step << "/" << p.total << " steps " << std::fixed << std::setprecision(0)
            << p.steps_per_second << "/s ETA " << clock(p.eta_seconds) << " | ep " << p.episode
            << " reward " << std::setprecision(1) << p.mean_reward << " cover "
            << std::setprecision(0) << 100 * p.coverage << "% eps " << std::setprecision(3)
            << p.epsilon << " tau " << std::setprecision(2) << p.tau << " best eff "
            << std::setprecision(3) << p.best_efficiency;
        if (p.validation_complete >= 0) {
          err << " valid " << p.validation_complete << "/" << p.validation_maps;
        }
        err << "   " << std::defaultfloat << std::flush;
      };
    }
    InterruptGuard interrupt_guard;
    const planner::StopCondition stop(&interruptFlag());
    const planner::rl::TrainResult result = planner::rl::train(request, stop, callbacks);
    if (!options->quiet) err << "\n";

    if (!options->log.empty()) {
      grid::writeTextAtomically(options->log, csvText(result.history));
      writeRewardPlot(plotPath(options->log), options->algo + " on " + trained_on, result.history);
    }
    if (!options->diagnostics.empty()) {
      grid::writeTextAtomically(options->diagnostics, diagnosticsCsv(result.diagnostics));
    }
    // Learning starts once the replay holds training.warmup_steps steps: a training that ends
    // before (with no demonstrations to pre-train on) writes the untrained network.
    if (result.updates == 0 && !stop.cancelled()) {
      err << "hcpp train: warning: " << result.steps << " steps do not pass training.warmup_steps ("
          << settings.rl.training.warmup_steps
          << "): the network was never updated; give more --steps or lower "
             "training.warmup_steps\n";
    }
    terminal.out << options->output << ": " << options->algo << " trained on " << trained_on
                 << " for " << result.steps << " steps (" << result.episodes << " episodes, "
                 << result.updates << " updates, " << std::fixed << std::setprecision(1)
                 << result.total_seconds << " s)\n"
                 << std::defaultfloat;
    const nlohmann::json& best = result.best_evaluation;
    if (!best.is_null() && best.contains("complete_maps")) {
      terminal.out << "  best greedy evaluation at step " << best["step"] << ": "
                   << best["complete_maps"] << " of " << best["maps"]
                   << " validation maps complete, path length " << std::setprecision(3)
                   << best["length_ratio"].get<double>() << " x tsp's on those\n"
                   << std::defaultfloat;
    } else if (!best.is_null()) {
      terminal.out << "  best greedy evaluation at step " << best["step"] << ": "
                   << (best["complete"].get<bool>() ? "complete" : "incomplete") << ", "
                   << best["path_length"] << " steps, coverage efficiency " << std::setprecision(4)
                   << best["coverage_efficiency"].get<double>() << ", redundancy "
                   << 100 * best["redundancy_rate"].get<double>() << " %\n"
                   << std::defaultfloat;
    }
    if (result.stopped_at_bound) {
      terminal.out
          << "  stopped early at step " << result.steps
          << ": the greedy route reached the map's coverage bound (training.stop_at_bound)\n";
    }
    if (result.interrupted) {
      terminal.out << "  interrupted: checkpoint " << request.checkpoint_path
                   << " (continue with --resume " << request.checkpoint_path << ")\n";
    } else {
      std::remove(request.checkpoint_path.c_str());  // a finished run needs no checkpoint
    }
    return result.interrupted ? interruptExitCode() : kExitOk;
  };
}

}  // namespace hcpp::cli
