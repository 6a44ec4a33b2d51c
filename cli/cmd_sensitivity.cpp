// `hcpp sensitivity MAP --param NAME[,NAME...] -o DIR`: the paper's Table 3. One setting at a
// time is moved by +-delta (relative) around its default and MoE-D3QN is retrained; the table
// gives coverage efficiency, redundancy and completion of each variant's greedy route beside the
// default's. With --init each variant is fine-tuned from a model (the shipped one: minutes
// instead of an hour for the study) rather than trained from nothing. Finished variants are kept
// in DIR/runs/ and reused by the one resume rule (solve/resume_book.h), so an interrupted study
// resumes; each variant trains, then runs the one solve pipeline (solve/solve.h). The variants
// and the table's text are experiment/sensitivity.h.
#include <CLI/CLI.hpp>

#include <algorithm>

#include <filesystem>
#include <iomanip>
#include <memory>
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
#include "experiment/sensitivity.h"
#include "grid/atomic_file.h"
#include "grid/errors.h"
#include "planner/energy_model.h"
#include "planner/planner.h"
#include "planner/rl/agent.h"
#include "planner/rl/trainer.h"
#include "solve/resumable_training.h"
#include "solve/resume_book.h"
#include "solve/solve.h"

namespace fs = std::filesystem;

namespace hcpp::cli {

namespace {

struct SensitivityOptions {
  std::string map_path;
  std::string params = "reward.non_task,reward.cover,reward.completion,training.tau_min";
  double delta = 0.3;
  long steps = 0;
  std::string algo = "moe-d3qn";
  std::string init;
  std::uint64_t seed = 0;
  int threads = 1;
  std::string output_dir;
  SettingsOptions settings;
};

}  // namespace

CommandRunner registerSensitivityCommand(CLI::App& app) {
  auto o = std::make_shared<SensitivityOptions>();
  CLI::App* cmd = app.add_subcommand(
      "sensitivity", "One-at-a-time +-delta study of reward weights and the gate temperature");
  cmd->add_option("MAP", o->map_path, "Task map (.map or task-map GeoTIFF)")->required();
  cmd->add_option("--param", o->params, "Comma-separated numeric settings to perturb")
      ->capture_default_str();
  cmd->add_option("--delta", o->delta, "Relative change, e.g. 0.3 for +-30 %")
      ->check(CLI::Range(0.001, 10.0))
      ->capture_default_str();
  cmd->add_option("--steps", o->steps, "Training steps per variant (default training.steps)")
      ->check(positiveNumber());
  cmd->add_option("--algo", o->algo, "Learned algorithm to retrain")->capture_default_str();
  cmd->add_option("--init", o->init,
                  "Fine-tune every variant from this model (general: the shipped one of --algo) "
                  "instead of training it from nothing; unless --config or --set say otherwise: " +
                      fineTuneDefaultsText() + ", and " + fineTuneEvalText())
      ->type_name("general|MODEL");
  cmd->add_option("--seed", o->seed, "Seed of every variant")
      ->check(nonNegativeNumber())  // "-1" would wrap to 2^64-1 silently
      ->capture_default_str();
  cmd->add_option("--threads", o->threads, "Torch threads")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("-o,--output", o->output_dir, "Output folder (created)")->required();
  addSettingsOptions(*cmd, o->settings);

  return [o](Terminal& terminal) -> int {
    solve::registerAllPlanners();
    if (!planner::isLearnedPlanner(o->algo)) {
      throw CLI::ValidationError("--algo", "'" + o->algo + "' is not a learned algorithm");
    }
    // Checked before anything is read or made: no shipped model, or no such file.
    const std::string init_model = o->init.empty() ? "" : initModelPath(o->init, o->algo);
    const SettingsOptions settings_options = withFineTuneDefaults(o->settings, init_model);
    AllSettings base;
    grid::SettingsRegistry base_registry;
    registerAllSettings(base_registry, base);
    loadSettings(settings_options, base_registry);
    // Variants that could not change what is measured are refused rather than tabulated.
    std::vector<std::string> params;
    std::stringstream list(o->params);
    for (std::string key; std::getline(list, key, ',');) {
      if (!key.empty()) params.push_back(key);
    }
    for (std::size_t i = 0; i < params.size(); ++i) {
      const std::string& param = params[i];
      if (std::find(params.begin(), params.begin() + i, param) != params.begin() + i) {
        throw CLI::ValidationError("--param", param + " is given twice");
      }
      if (param == "training.steps" && o->steps > 0) {
        throw CLI::ValidationError("--param",
                                   "training.steps is varied, and --steps would fix it for every "
                                   "variant; leave --steps out (or set training.steps)");
      }
      if (param.rfind("uav.", 0) == 0 && base.planner.energy.units == "cells") {
        throw CLI::ValidationError(
            "--param", param + " is a setting of the physical UAV, which the paper's units " +
                           "(energy.units=cells, --preset paper) do not use; vary energy.* " +
                           "instead, or leave out --preset paper");
      }
      if (param.rfind("export.", 0) == 0) {
        throw CLI::ValidationError("--param", param +
                                                  " only shapes exported files, not the "
                                                  "route this table measures");
      }
    }
    const std::vector<experiment::SensitivityVariant> variants =
        experiment::sensitivityVariants(base_registry, o->params, o->delta);
    applyStepsOption(o->steps, base_registry);  // after: a variant moves the configured value
    std::error_code ec;
    const fs::path out(o->output_dir);
    if (fs::exists(out, ec) && !fs::is_directory(out, ec)) {
      throw InputError("-o " + o->output_dir + ": is a file; give a folder");
    }
    const grid::TaskMap map = loadTaskMap(o->map_path);
    map.validate(o->map_path);
    // Settings no flight can have on this map: refused before the first variant, not in it.
    [[maybe_unused]] const planner::EnergyModel fits(base.planner.energy, base.planner.uav,
                                                     map.geo().cell_size);
    const OutputFolder out_folder(o->output_dir);
    const OutputFolder runs_folder((out / "runs").string());
    planner::rl::setTorchThreads(o->threads);
    // The one resume rule (solve/resume_book.h).
    const solve::ResumeBook book((out / "runs" / "run_state.json").string());
    InterruptGuard interrupt_guard;
    const planner::StopCondition stop(&interruptFlag());

    std::string md = experiment::sensitivityTableHead(o->algo, o->map_path, o->delta, o->seed,
                                                      base.rl.training.steps, init_model);
    int index = 0;
    for (const experiment::SensitivityVariant& v : variants) {
      ++index;
      AllSettings settings;
      grid::SettingsRegistry registry;
      registerAllSettings(registry, settings);
      loadSettings(settings_options, registry);
      if (!v.key.empty()) {
        std::ostringstream assignment;
        assignment << v.key << "=" << std::setprecision(10) << v.value;
        registry.applyOverride(assignment.str(), "--param " + v.key);
      }
      applyStepsOption(o->steps, registry);
      const std::string& tag = v.tag;
      const fs::path run_file = out / "runs" / (tag + ".json");
      terminal.err << "[" << index << "/" << variants.size() << "] " << v.name << ": ";
      const ProgressLineOnError end_line(terminal.err);
      solve::SolveRequest request;
      request.map = &map;
      request.map_path = o->map_path;
      request.algorithm = o->algo;
      request.options.model_path = (out / "runs" / (tag + ".pt")).string();
      request.settings = settings.planner;
      request.settings_tree = registry.toJson();
      request.seed = o->seed;
      request.route_path = run_file.string();
      // An earlier run stands in for this one only if it had the same map, settings (the
      // variant, --config, --set, --steps), seed and starting model, and that model is not
      // newer than it; otherwise it is run again and replaced.
      const solve::ResumeKey resume_key = solve::resumeKey(request, init_model);
      grid::Route route;
      if (book.upToDate(tag, resume_key.signature, resume_key.inputs, {request.route_path})) {
        route = grid::readRouteFile(request.route_path);
        terminal.err << "kept from an earlier run\n";
      } else {
        planner::rl::TrainRequest train_request = makeTrainRequest(
            settings, &map, o->map_path, o->algo, o->seed, 0, request.options.model_path);
        train_request.init_path = init_model;
        if (!init_model.empty()) train_request.eval_every = fineTuneEvalEvery(map);
        planner::rl::TrainCallbacks callbacks;
        callbacks.progress = tenthsProgress(terminal.err, false);
        const planner::rl::TrainResult trained = solve::resumableTraining(
            std::move(train_request), book, tag, resume_key, stop, callbacks);
        if (trained.interrupted) {
          terminal.err << " interrupted; run again to go on from its checkpoint\n";
          return interruptExitCode();
        }
        solve::SolveResult solved = solve::solve(request, stop);
        if (solved.interrupted) {
          terminal.err << " interrupted; run again to resume\n";
          return interruptExitCode();
        }
        route = std::move(solved.plan.route);
        book.done(tag, resume_key.signature, resume_key.inputs);
        terminal.err << " " << route.metrics.covered << "/" << route.metrics.task_cells
                     << " covered\n";
      }
      md += experiment::sensitivityTableRow(v, route);
    }
    grid::writeTextAtomically((out / "table.md").string(), md);
    terminal.out << (out / "table.md").string() << ": " << variants.size() << " variants\n";
    return kExitOk;
  };
}

}  // namespace hcpp::cli
