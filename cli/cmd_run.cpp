// `hcpp run INPUT -o OUT_DIR`: the whole job. CCC raster -> task map -> (training, for a learned
// algorithm without --model) -> route -> GeoJSON, KML and QGroundControl mission -> picture, and
// a summary.md. A stage is skipped by the one resume rule (solve/resume_book.h: its outputs
// exist, are newer than its inputs and were made with the same signature, recorded in
// OUT_DIR/run_state.json), so an interrupted run picks up where it stopped. The route stage is
// the one solve pipeline (solve/solve.h), as in plan, compare and sensitivity.
#include <CLI/CLI.hpp>

#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <memory>
#include <optional>
#include <ostream>
#include <sstream>

#include "cli/app.h"
#include "cli/exit_codes.h"
#include "cli/interrupt.h"
#include "cli/option_checks.h"
#include "cli/output_folder.h"
#include "cli/route_check.h"
#include "cli/route_summary.h"
#include "cli/settings_tree.h"
#include "cli/task_map_loader.h"
#include "cli/taskmap_stage.h"
#include "cli/training_support.h"
#include "geo/export.h"
#include "geo/export_crs.h"
#include "geo/plot.h"
#include "geo/render.h"
#include "geo/sorties.h"
#include "geo/station_pads.h"
#include "grid/atomic_file.h"
#include "grid/checksum.h"
#include "grid/errors.h"
#include "grid/taskmap_geotiff.h"
#include "planner/energy_model.h"
#include "planner/load_search.h"
#include "planner/metrics.h"
#include "planner/planner.h"
#include "planner/rl/agent.h"
#include "planner/rl/model_file.h"
#include "planner/rl/trainer.h"
#include "solve/resumable_training.h"
#include "solve/resume_book.h"
#include "solve/solve.h"

namespace fs = std::filesystem;

namespace hcpp::cli {

namespace {

// The run refuses, before any work, an input that one of its stages would overwrite or delete
// in the output folder: the files it writes there, and the sortie missions of an earlier run,
// which it removes when the new route has fewer. (`model` is written only when training; a
// --model in the folder is read, not written.)
void refuseInputsAmongRunOutputs(const fs::path& out, const std::vector<std::string>& inputs,
                                 const std::string& model_input, bool trains) {
  std::vector<std::string> names = {"taskmap.tif",      "taskmap.qml", "taskmap.png",
                                    "run_state.json",   "route.json",  "route.geojson",
                                    "route.kml",        "route.png",   "route.qml",
                                    "route.points.qml", "route.plan",  "summary.md"};
  if (trains) names.insert(names.end(), {"model.pt", "model.pt.ckpt", "train.png"});
  std::vector<std::string> all = inputs;
  if (!model_input.empty()) all.push_back(model_input);
  const auto refuse = [&](const std::string& written, const std::string& input) {
    throw InputError("-o " + out.string() + ": hcpp run writes " + written +
                     ", which is also an input (" + input +
                     "); move that input or choose another output folder");
  };
  for (const std::string& in : all) {
    if (in.empty()) continue;
    for (const std::string& name : names) {
      const std::string written = (out / name).string();
      if (grid::sameFile(written, in)) refuse(written, in);
    }
    const std::string name = fs::path(in).filename().string();
    const bool sortie_mission = name.rfind("route.sortie-", 0) == 0 && name.size() > 18 &&
                                name.compare(name.size() - 5, 5, ".plan") == 0;
    if (sortie_mission && grid::sameFile((out / name).string(), in)) {
      refuse((out / name).string(), in);
    }
  }
}

struct RunOptions {
  TaskMapCliOptions taskmap;
  std::string output_dir;
  std::string algo = "swath";  // flyable straight passes without training (docs/usage.md)
  long steps = 0;
  std::uint64_t seed = 0;
  std::string model;
  std::string init;
  std::string search = "greedy";
  bool no_repair = false;
  bool train = false;
  bool allow_incomplete = false;
  int threads = 1;  // 2 measured slower: the layers are too small to split (docs/benchmarks.md)
  SettingsOptions settings;
};

// " (... an earlier run's ...)" when `output_dir` holds a route or sortie missions written
// before `started`; else empty.
std::string earlierRunNote(const std::string& output_dir, fs::file_time_type started) {
  std::error_code ec;
  const fs::path out(output_dir);
  if (output_dir.empty() || !fs::is_directory(out, ec)) return "";
  const auto earlier = [&](const fs::path& file) {
    std::error_code time_ec;
    const fs::file_time_type written = fs::last_write_time(file, time_ec);
    return !time_ec && written < started;
  };
  std::size_t missions = 0;
  for (const std::string& f : geo::existingSortieMissionFiles((out / "route.plan").string())) {
    missions += earlier(f) ? 1 : 0;
  }
  const bool route = earlier(out / "route.json");
  if (!route && missions == 0) return "";
  return " (" + output_dir + " still holds an earlier run's " +
         (route ? std::string("route") : std::string()) + (route && missions ? " and " : "") +
         (missions ? std::to_string(missions) + " mission file" + (missions == 1 ? "" : "s")
                   : std::string()) +
         ", not this command's)";
}

}  // namespace

CommandRunner registerRunCommand(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand(
      "run",
      "The whole job: raster -> task map -> (training) -> route -> GeoJSON/KML/mission + "
      "picture + summary.md");
  cmd->add_option("INPUT", o->taskmap.input,
                  "CCC raster, any format GDAL reads (optional with --index and --bN FILE)");
  cmd->add_option("-o,--output", o->output_dir, "Output folder (created)")->required();
  addTaskMapOptions(*cmd, o->taskmap);
  cmd->add_option("--algo", o->algo, "Planner")->capture_default_str();
  cmd->add_flag("--train", o->train,
                "Learned algorithms: train a model on this field first, even where a general "
                "model is shipped (models/moe-d3qn-general.pt, used otherwise)");
  cmd->add_option("--steps", o->steps, "Training steps (learned algorithms; implies --train)")
      ->check(positiveNumber());
  cmd->add_option("--seed", o->seed, "Random seed")
      ->check(nonNegativeNumber())  // "-1" would wrap to 2^64-1 silently
      ->capture_default_str();
  cmd->add_option("--model", o->model, "Trained model to plan with (skips training)");
  cmd->add_option("--init", o->init,
                  "Learned algorithms: fine-tune this model on the field first, 'general' for "
                  "the shipped one (implies --train). Fine-tuning defaults, before --config and "
                  "--set: " +
                      fineTuneDefaultsText());
  cmd->add_option("--search", o->search, kSearchHelp)->capture_default_str();
  cmd->add_flag("--no-repair", o->no_repair, "Do not finish an incomplete learned route with tsp");
  cmd->add_flag("--allow-incomplete", o->allow_incomplete,
                "Write missions and exit 0 even when the route leaves task cells uncovered");
  cmd->add_option("--threads", o->threads, "Torch threads")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  addSettingsOptions(*cmd, o->settings);

  const auto job = [o](Terminal& terminal) -> int {
    solve::registerAllPlanners();
    const std::vector<std::string> known = planner::plannerNames();
    if (std::find(known.begin(), known.end(), o->algo) == known.end()) {
      std::string names;
      for (const std::string& name : known) names += (names.empty() ? "" : ", ") + name;
      throw CLI::ValidationError("--algo",
                                 "'" + o->algo + "' is not an algorithm; use one of " + names);
    }
    const bool learned = planner::isLearnedPlanner(o->algo);
    if (!learned && !o->model.empty()) {
      throw CLI::ValidationError("--model", "--algo " + o->algo + " does not use a model");
    }
    if (!learned && o->train) {
      throw CLI::ValidationError("--train", "--algo " + o->algo + " does not train");
    }
    if (o->train && !o->model.empty()) {
      throw CLI::ValidationError("--train", "--model gives the model; drop one of them");
    }
    if (!learned && !o->init.empty()) {
      throw CLI::ValidationError("--init", "--algo " + o->algo + " does not train");
    }
    if (!o->init.empty() && !o->model.empty()) {
      throw CLI::ValidationError("--init",
                                 "--model gives the model to plan with; drop one of them");
    }
    const std::string init_model = o->init.empty() ? "" : initModelPath(o->init, o->algo);
    if (!learned && o->search != "greedy") {
      throw CLI::ValidationError("--search", "--algo " + o->algo + " is not a learned planner");
    }
    planner::PlanSearch search;
    try {
      search = planner::parseSearch(o->search);
    } catch (const InputError& e) {
      throw CLI::ValidationError(e.what());
    }
    AllSettings settings;
    grid::SettingsRegistry registry;
    registerAllSettings(registry, settings);
    loadSettings(withFineTuneDefaults(o->settings, init_model), registry);
    // One swath per cell row by default: the planner's passes are then the sprayer's.
    resolveTaskMapSettings(o->taskmap, settings.taskmap, settings.planner.uav.swath_m);
    const double cell_size = o->taskmap.settings.cell_size;
    // Settings no flight can have at this cell size (a tank smaller than one cell's dose) are
    // refused before the task map is built, not after.
    // (A cell size that is no size at all is the task-map stage's to refuse, as a usage error.)
    if (cell_size > 0 && std::isfinite(cell_size)) {
      [[maybe_unused]] const planner::EnergyModel fits(settings.planner.energy,
                                                       settings.planner.uav, cell_size);
    }
    std::error_code ec;
    const fs::path out(o->output_dir);
    const OutputFolder out_folder(o->output_dir);
    const auto path = [&out](const std::string& name) { return (out / name).string(); };
    std::vector<std::string> inputs = taskMapInputFiles(o->taskmap);
    inputs.push_back(o->settings.config_file);
    inputs.push_back(init_model);
    refuseInputsAmongRunOutputs(out, inputs, o->model, learned && o->model.empty());
    if (!o->model.empty()) {
      std::error_code model_ec;
      if (!fs::is_regular_file(o->model, model_ec)) {
        throw InputError("--model " + o->model + ": file not found; give a model file from " +
                         "hcpp train, or leave --model out to use the shipped model");
      }
    }
    // The run writes missions, and a UAV flying passes one cell apart at another swath would
    // not put down what the route plans (nor use the litres it counts).
    if (cell_size > 0 && std::isfinite(cell_size)) {
      const std::string swath =
          planner::swathMismatchWarning(settings.planner.energy, settings.planner.uav, cell_size);
      if (!swath.empty()) throw InputError(missionSwathRefusal(swath));
    }
    // Within the tolerance, but not the swath: what that does on the ground, said once on stderr
    // and in summary.md.
    std::string swath_note;
    const double swath_m = settings.planner.uav.swath_m;
    if (settings.planner.energy.units == "si" && cell_size > 0 && std::isfinite(cell_size) &&
        std::abs(cell_size - swath_m) > 0.01 * swath_m) {
      std::ostringstream note;
      note << std::setprecision(3) << "cells of " << cell_size << " m with the " << swath_m
           << " m swath (uav.swath_m): passes " << cell_size << " m apart "
           << (cell_size > swath_m ? "leave a strip of " : "overlap by ")
           << std::abs(cell_size - swath_m) << " m "
           << (cell_size > swath_m ? "unsprayed" : "sprayed twice") << " along each ("
           << std::setprecision(2) << 100.0 * std::abs(cell_size - swath_m) / cell_size
           << " % of the field)";
      swath_note = note.str();
      terminal.err << "hcpp run: note: " << swath_note << "\n";
    }
    const std::string unused = ignoredInPaperUnitsNote(o->settings, settings.planner);
    if (!unused.empty()) terminal.err << "hcpp run: note: " << unused << "\n";
    // Missions of a physical route fly its planned speeds (export reads them from the route).
    if (settings.planner.energy.units == "si") {
      const std::string speeds =
          plannedSpeedsRefusal(settings.export_settings, settings.planner.uav, registry);
      if (!speeds.empty()) throw CLI::ValidationError("--set", speeds);
    }
    // The load search would refuse a load given beside it, after the task map was built.
    planner::checkLoadSearchSettings(settings.planner.uav);
    // A folder with no run_state.json (not a run's, or a run stopped before its first stage
    // was recorded) but with files of the names a run writes: said once, so that a user's own
    // route.json is not written over without a word.
    {
      std::error_code exists;
      if (!fs::exists(path("run_state.json"), exists)) {
        std::string found;
        for (const char* name : {"taskmap.tif", "route.json", "route.geojson", "route.kml",
                                 "route.png", "summary.md"}) {
          if (fs::exists(path(name), exists))
            found += (found.empty() ? "" : ", ") + std::string(name);
        }
        if (!found.empty()) {
          terminal.err << "hcpp run: note: " << o->output_dir << " holds " << found
                       << " that no run recorded (no run_state.json); this run writes over them\n";
        }
      }
    }
    // What a killed earlier run left half-written (hidden temporary files) goes first.
    grid::removeAbandonedTemporaryFiles(o->output_dir);
    // The one resume rule (solve/resume_book.h), its book in OUT_DIR/run_state.json.
    const solve::ResumeBook book(path("run_state.json"));
    InterruptGuard interrupt_guard;
    const planner::StopCondition stop(&interruptFlag());
    const auto started = std::chrono::steady_clock::now();
    std::ostream& err = terminal.err;
    auto announce = [&err](const std::string& stage, bool skipped) {
      err << "== " << stage << (skipped ? ": up to date, skipped" : "") << "\n";
    };
    // Once a stage runs again, the earlier route and what was made from it (missions, drawings,
    // summary) describe another flight (another field, battery or model): they go before the
    // stage starts, so that neither an interrupt nor a failure can leave missions an operator
    // might fly beside a changed job.
    auto discardEarlierRoute = [&] {
      std::vector<std::string> derived = {path("route.json"),    path("route.plan"),
                                          path("route.geojson"), path("route.kml"),
                                          path("route.png"),     path("summary.md")};
      for (const std::string& f : geo::existingSortieMissionFiles(path("route.plan"))) {
        derived.push_back(f);
      }
      std::error_code remove_ec;
      for (const std::string& f : derived) fs::remove(f, remove_ec);
    };

    // 1. Task map.
    // Derived from the options themselves, so no option can be left out of it.
    const nlohmann::json taskmap_signature =
        taskMapSignature(o->taskmap, registry.toJson()["taskmap"]);
    const std::string taskmap_tif = path("taskmap.tif");
    // Its inputs are the raster and vector files alone: every setting it uses, a config file's
    // too, is in the signature, so editing the UAV's settings does not classify the raster again.
    const std::vector<std::string> taskmap_inputs = taskMapSourceFiles(o->taskmap);
    if (book.upToDate("taskmap", taskmap_signature, taskmap_inputs, {taskmap_tif})) {
      announce("task map", true);
    } else {
      announce("task map", false);
      TaskMapOutputs outputs;
      outputs.tif = taskmap_tif;
      outputs.preview = path("taskmap.png");
      // A task map rebuilt byte for byte (an option spelt another way, a touched input, a book
      // of an older build) keeps its time and the route made from it: nothing downstream is
      // out of date.
      std::error_code tif_ec;
      std::optional<std::pair<std::string, fs::file_time_type>> earlier;
      if (fs::is_regular_file(taskmap_tif, tif_ec)) {
        earlier.emplace(grid::fileFingerprint(taskmap_tif),
                        fs::last_write_time(taskmap_tif, tif_ec));
      }
      // The stage refuses what the inputs cannot give (thresholds, floor, start) before it
      // writes anything, so the earlier route goes only once a new task map is there: a refused
      // run leaves the earlier run's whole folder.
      runTaskMapStage(o->taskmap, outputs, terminal);
      // (Not when an input is newer than the earlier task map: the stage would then never be up
      // to date again.)
      bool inputs_older = true;
      for (const std::string& input : taskmap_inputs) {
        std::error_code input_ec;
        const auto time = fs::last_write_time(input, input_ec);
        inputs_older = inputs_older && !input_ec && earlier && time <= earlier->second;
      }
      if (earlier && !tif_ec && inputs_older &&
          grid::fileFingerprint(taskmap_tif) == earlier->first) {
        fs::last_write_time(taskmap_tif, earlier->second, tif_ec);
      } else {
        discardEarlierRoute();
      }
      book.done("taskmap", taskmap_signature, taskmap_inputs);
    }
    const grid::TaskMap map = loadTaskMap(taskmap_tif);
    map.validate(taskmap_tif);

    // 2. Training.
    std::string model = o->model;
    double train_seconds = 0;
    std::string model_origin = o->model.empty() ? "" : "given, `" + o->model + "`";
    // The shipped general model plans any field without a training run (hierarchically beyond
    // the map size it was trained on); --train or --steps asks for a model of this field.
    if (learned && model.empty() && !o->train && o->steps == 0 && init_model.empty()) {
      model = planner::rl::shippedModelPath(planner::rl::parseAlgorithm(o->algo));
      if (!model.empty()) err << "== training: none, planning with the shipped general model\n";
      model_origin = "the shipped general model, `" + model + "`, no training";
    }
    if (learned && model.empty()) {
      model = path("model.pt");
      const long steps = o->steps > 0 ? o->steps : settings.rl.training.steps;
      model_origin = "`model.pt`, " +
                     std::string(init_model.empty() ? "trained on this field"
                                                    : "fine-tuned on this field "
                                                      "from `" +
                                                          init_model + "`") +
                     " for " + std::to_string(steps) + " steps";
      const nlohmann::json signature = {{"algo", o->algo},
                                        {"steps", o->steps},
                                        {"seed", o->seed},
                                        {"init", init_model},
                                        {"settings", registry.toJson()}};
      std::vector<std::string> train_inputs = {taskmap_tif};
      if (!init_model.empty()) train_inputs.push_back(init_model);
      if (book.upToDate("train", signature, train_inputs, {model})) {
        announce("training", true);
      } else {
        announce("training " + o->algo, false);
        discardEarlierRoute();
        // Until it ends, model.pt is no finished training's (an interrupted one writes the
        // model so far): the book stops vouching for the earlier one.
        book.done("train", nlohmann::json("under way"), train_inputs);
        planner::rl::setTorchThreads(o->threads);
        planner::rl::TrainRequest request =
            makeTrainRequest(settings, &map, taskmap_tif, o->algo, o->seed, o->steps, model);
        request.init_path = init_model;
        if (!init_model.empty()) request.eval_every = fineTuneEvalEvery(map);
        planner::rl::TrainCallbacks callbacks;
        std::vector<double> steps_x, rewards;
        callbacks.progress = tenthsProgress(err, true);
        callbacks.episode = [&](const planner::rl::EpisodeRecord& e) {
          steps_x.push_back(static_cast<double>(e.end_step));
          rewards.push_back(e.reward);
        };
        const planner::rl::TrainResult trained = solve::resumableTraining(
            request, book, "train", {signature, train_inputs}, stop, callbacks,
            [&err](const std::string& why) {
              err << "hcpp run: note: " << why << "; training from the start\n";
            });
        train_seconds = trained.total_seconds;
        if (trained.interrupted) {
          err << "hcpp run: interrupted during training; run the same command again to resume "
                 "from "
              << solve::checkpointPathFor(model) << "\n";
          return interruptExitCode();
        }
        if (!rewards.empty()) {
          geo::writeLinePlot(path("train.png"), o->algo + " training: episode reward",
                             "training step", "reward", {{o->algo, steps_x, rewards, true}});
        }
        book.done("train", signature, train_inputs);
      }
    }

    // (A task map from an earlier run at the resolved cell size passed the check above.)

    // 3. Route.
    const std::string route_path = path("route.json");
    solve::SolveRequest request;
    request.map = &map;
    request.map_path = path("taskmap.tif");  // the route names it "taskmap.tif"
    request.algorithm = o->algo;
    request.options.model_path = model;
    request.options.repair = learned && !o->no_repair;
    request.options.beam_width = search.beam_width;
    request.options.rollout_candidates = search.rollout_candidates;
    request.settings = settings.planner;
    request.settings_tree = registry.toJson();
    request.seed = o->seed;
    request.route_path = route_path;
    request.progress = [&err](const std::string& note) { err << "hcpp run: " << note << "\n"; };
    nlohmann::json plan_signature = solve::solveSignature(request);
    // The export settings reach the missions, not the route: changing one re-exports only.
    if (plan_signature["settings"].is_object()) plan_signature["settings"].erase("export");
    const std::vector<std::string> plan_inputs = {taskmap_tif, model};
    if (book.upToDate("plan", plan_signature, plan_inputs, {route_path})) {
      announce("route", true);
    } else {
      announce("route (" + o->algo + ")", false);
      discardEarlierRoute();
      // As in training: torch's default pool splits these small layers across threads, which
      // on a busy machine made the demo's rollout search take 372 s instead of 34.
      if (learned) planner::rl::setTorchThreads(o->threads);
      const solve::SolveResult solved = solve::solve(request, stop);
      if (solved.interrupted) {
        // A route cut short by Ctrl-C is no result: nothing is written or marked done.
        err << "hcpp run: interrupted while planning; run the same command again to plan\n";
        return interruptExitCode();
      }
      printRouteMetrics(terminal.out, solved.plan.route);
      const std::string load_hint = partialLoadHint(solved.plan.route, settings.planner);
      if (!load_hint.empty()) err << "hcpp run: note: " << load_hint << "\n";
      book.done("plan", plan_signature, plan_inputs);
    }
    const grid::Route route = grid::readRouteFile(route_path);
    const bool flyable = solve::routeAccepted(route, o->allow_incomplete);

    // 4. Exports and the picture. Missions, one per sortie, only for a route that covers the
    // field (or with --allow-incomplete): what a UAV flies must be the whole job.
    std::vector<std::string> written = {taskmap_tif, path("taskmap.qml"), path("taskmap.png")};
    if (!model.empty()) written.push_back(model);
    written.push_back(route_path);
    const std::vector<geo::SortieSummary> sorties =
        geo::summarizeSorties(route, map.geo().cell_size);
    // A route of one sortie would be written to the -o path itself: name it as a sortie too.
    const int sortie_count = static_cast<int>(sorties.size());
    const std::string mission_output =
        sortie_count == 1 ? geo::sortieMissionPath(path("route.plan"), 1, 1) : path("route.plan");
    std::vector<std::string> exports = {path("route.geojson"), path("route.kml"),
                                        path("route.png")};
    std::vector<std::string> missions;
    for (int i = 1; flyable && i <= sortie_count; ++i) {
      missions.push_back(geo::sortieMissionPath(path("route.plan"), i, sortie_count));
    }
    // Missions of an earlier run of this folder that this route does not have must not stay.
    for (const std::string& stale : geo::existingSortieMissionFiles(path("route.plan"))) {
      if (std::find(missions.begin(), missions.end(), stale) == missions.end()) {
        fs::remove(stale, ec);
      }
    }
    std::vector<std::string> export_outputs = exports;
    export_outputs.insert(export_outputs.end(), missions.begin(), missions.end());
    std::vector<std::string> warnings;
    std::vector<int> sortie_items;
    std::optional<int> mission_turns;  // known when this run wrote the missions
    std::optional<geo::SprayFootprint> footprint;  // likewise
    // Missions fly the speeds the route was planned with.
    if (route.energy_units == "si") {
      settings.export_settings.speed_m_s = settings.planner.uav.spray_speed_m_s;
      settings.export_settings.transit_speed_m_s = settings.planner.uav.transit_speed_m_s;
    }
    nlohmann::json export_signature = registry.toJson()["export"];
    export_signature["missions"] = flyable;
    const std::vector<std::string> export_inputs = {route_path, taskmap_tif};
    if (book.upToDate("export", export_signature, export_inputs, export_outputs)) {
      announce("exports and picture", true);
    } else {
      announce("exports and picture", false);
      for (const auto& [file, format] : {std::pair{exports[0], geo::ExportFormat::GeoJson},
                                         std::pair{exports[1], geo::ExportFormat::Kml}}) {
        geo::ExportOptions export_options;
        export_options.format = format;
        export_options.settings = settings.export_settings;
        if (route.energy_units == "si") {
          export_options.step_seconds = planner::stepSeconds(
              route.steps, planner::EnergyModel(settings.planner.energy, settings.planner.uav,
                                                map.geo().cell_size));
        }
        const geo::ExportResult result = geo::exportRoute(map, route, file, export_options);
        warnings.insert(warnings.end(), result.warnings.begin(), result.warnings.end());
      }
      if (flyable && !route.steps.empty()) {
        if (route.energy_units != "si") warnings.push_back(paperUnitsMissionWarning(map));
        const std::string altitude = missionAltitudeWarning(settings.export_settings);
        if (!altitude.empty()) warnings.push_back(altitude);
        geo::ExportOptions export_options;
        export_options.format = geo::ExportFormat::Plan;
        export_options.settings = settings.export_settings;
        export_options.per_sortie = true;
        export_options.should_stop = [] { return interruptFlag().load(); };
        const geo::ExportResult result =
            geo::exportRoute(map, route, mission_output, export_options);
        if (result.interrupted) {
          // All sorties or none; the stage is not marked done, so the next run writes them.
          err << "hcpp run: interrupted while writing the missions (none of them written); run "
                 "the same command again to write them\n";
          return interruptExitCode();
        }
        warnings.insert(warnings.end(), result.warnings.begin(), result.warnings.end());
        sortie_items = result.sortie_items;
        mission_turns = result.mission_manoeuvres;
        footprint = result.footprint;
        if (footprint) err << "hcpp run: " << footprintLine(*footprint) << "\n";
      }
      geo::RenderOptions render;
      render.title = "hcpp run: " + route.planner;
      geo::writePicture(exports[2], geo::renderRoute(map, route, render));
      book.done("export", export_signature, export_inputs);
    }
    for (const std::string& w : warnings) err << "hcpp run: warning: " << w << "\n";
    written.insert(written.end(), exports.begin(), exports.end());
    written.insert(written.end(), missions.begin(), missions.end());
    written.push_back(path("route.qml"));
    written.push_back(path("route.points.qml"));

    // 5. Summary. Rewritten only when what it describes changed: a rerun that skipped the
    // export does not know the missions' turns any more, and would drop them.
    const nlohmann::json summary_signature = {
        {"plan", plan_signature}, {"export", export_signature}, {"algo", o->algo}};
    std::vector<std::string> summary_inputs = {route_path, taskmap_tif};
    summary_inputs.insert(summary_inputs.end(), missions.begin(), missions.end());
    const bool summary_current =
        book.upToDate("summary", summary_signature, summary_inputs, {path("summary.md")});
    if (!summary_current && sortie_items.empty()) {
      // The missions this route already had: their item counts, read back.
      for (const std::string& mission : missions) {
        std::error_code exists;
        if (!fs::exists(mission, exists)) break;
        try {
          sortie_items.push_back(static_cast<int>(
              nlohmann::json::parse(grid::readTextFile(mission))["mission"]["items"].size()));
        } catch (const std::exception&) {
          sortie_items.clear();
          break;
        }
      }
    }
    const grid::ClassCounts counts = map.counts();
    // Without INPUT the raster is the band files (--index from --b4 ... alone).
    std::string input = o->taskmap.input.empty() ? "" : "`" + o->taskmap.input + "`";
    const TaskMapCliOptions& t = o->taskmap;
    for (const auto& [flag, band] : {std::pair{"--b3", &t.b3},
                                     {"--b4", &t.b4},
                                     {"--b5", &t.b5},
                                     {"--b6", &t.b6},
                                     {"--b7", &t.b7},
                                     {"--b8", &t.b8},
                                     {"--b8a", &t.b8a},
                                     {"--b11", &t.b11},
                                     {"--b12", &t.b12},
                                     {"--scl", &t.scl}}) {
      if (band->empty()) continue;
      input += std::string(input.empty() ? "" : ", ") + flag + " `" + *band + "`";
    }
    std::ostringstream md;
    md << "# hcpp run\n\n"
       << "- input: " << input << "\n"
       << "- task map: `taskmap.tif`, " << map.rows() << " x " << map.cols() << " cells of "
       << map.geo().cell_size << " m in " << grid::crsShortName(map.geo().crs_wkt) << "\n"
       << "- algorithm: " << o->algo << ", seed " << o->seed << "\n";
    // How the priorities were made, from the task map's own record: an agronomist reading the
    // summary sees what the levels mean (an index, its thresholds, which end is priority 1).
    const auto meta = [&](const char* key) {
      const auto found = map.metadata().find(key);
      return found == map.metadata().end() ? std::string() : found->second;
    };
    if (!meta("value").empty()) md << "- classified: " << meta("value") << "\n";
    if (!meta("threshold_method").empty()) {
      md << "- levels: " << meta("threshold_method") << "; thresholds " << meta("thresholds")
         << (meta("level_order").empty() ? "" : "; " + meta("level_order")) << "\n";
    }
    if (!meta("aoi").empty()) md << "- field boundary: `" << meta("aoi") << "`\n";
    if (!meta("obstacles").empty()) {
      md << "- obstacles: `" << meta("obstacles") << "`"
         << (meta("obstacle_buffer_m").empty() ? ""
                                               : ", grown by " + meta("obstacle_buffer_m") + " m")
         << "\n";
    }
    if (!meta("stations").empty()) md << "- stations: `" << meta("stations") << "`\n";
    if (!model_origin.empty()) md << "- model: " << model_origin << "\n";
    // The UAV the route was planned for, so that missions are not flown with another one.
    const planner::UavSettings& uav = settings.planner.uav;
    if (route.energy_units == "si") {
      md << std::defaultfloat << "- UAV: battery " << uav.battery_wh << " Wh (" << uav.reserve * 100
         << " % kept in reserve), tank " << uav.tank_l << " L, " << uav.application_rate_l_ha
         << " L/ha, swath " << uav.swath_m << " m, spraying at " << uav.spray_speed_m_s
         << " m/s, transit at " << uav.transit_speed_m_s << " m/s\n";
    } else {
      md << "- energy model: the paper's per-cell units (`--preset paper`), not a UAV's\n";
    }
    std::string given;
    if (!o->settings.preset.empty()) given += "`--preset " + o->settings.preset + "`";
    if (!o->settings.config_file.empty()) {
      given +=
          std::string(given.empty() ? "" : ", ") + "`--config " + o->settings.config_file + "`";
    }
    for (const std::string& set : o->settings.overrides) {
      given += std::string(given.empty() ? "" : ", ") + "`--set " + set + "`";
    }
    md << "- settings: " << (given.empty() ? "the defaults" : given) << "\n";
    md << "\n"
       << "| class | cells | hectares |\n|---|---|---|\n";
    for (int k = 1; k <= map.levels(); ++k) {
      md << "| priority " << k << " | " << counts.per_level[k - 1] << " | " << std::fixed
         << std::setprecision(2) << map.hectares(counts.per_level[k - 1]) << " |\n";
    }
    md << "| non-task | " << counts.non_task << " | " << map.hectares(counts.non_task) << " |\n"
       << "| obstacle | " << counts.obstacle << " | " << map.hectares(counts.obstacle) << " |\n\n";
    // What the task map's stage warned about (a bare field, noise classes, a far zone) stays
    // with the route, for whoever reads the summary instead of the terminal.
    if (const auto warning = map.metadata().find("warning"); warning != map.metadata().end()) {
      md << "**Task map warning:** " << warning->second << ".\n\n";
    }
    if (!swath_note.empty()) md << "Note: " << swath_note << ".\n\n";
    md << "## Route\n\n```\n";
    printRouteMetrics(md, route);
    md << "```\n\n";
    if (route.planners.size() > 1) {
      // "station" is the environment's own flight to a station when the battery or tank runs
      // low, in every planner's route; the others are the planner's helpers (a*, tsp).
      std::vector<int> by_planner(route.planners.size(), 0);
      for (const grid::RouteStep& s : route.steps) {
        if (s.planner >= 0 && s.planner < int(by_planner.size())) ++by_planner[s.planner];
      }
      md << "Of the " << route.steps.size() << " steps, ";
      for (std::size_t i = 0; i < by_planner.size(); ++i) {
        md << (i == 0                       ? ""
               : i + 1 == by_planner.size() ? " and "
                                            : ", ")
           << by_planner[i] << " came from " << route.planners[i];
      }
      md << ".\n\n";
    }
    if (!sorties.empty()) {
      const planner::EnergyModel model(settings.planner.energy, settings.planner.uav,
                                       map.geo().cell_size);
      const bool si = route.energy_units == "si";
      // The route's own load: uav.auto_load chose it while planning.
      const double load = routePlannerSettings(route, route_path).uav.load_l;
      std::ostringstream fill;
      if (si && load > 0) {
        fill << " Load " << load << " L before every sortie, the first too ("
             << (settings.planner.uav.auto_load ? "uav.auto_load chose it" : "uav.load_l")
             << "; the tank holds " << settings.planner.uav.tank_l << " L).";
      }
      md << "## Sorties\n\n"
         << "Each sortie takes off, sprays and lands; batteries are swapped and the tank refilled"
         << " between them." << fill.str() << "\n\n";
      const std::string load_note = partialLoadHint(route, settings.planner);
      if (!load_note.empty()) md << "Note: " << load_note << ".\n\n";
      // Where the crew waits: stations by number and position, so that a sortie landing at
      // another station than it left is seen in the table.
      const geo::Wgs84Transform to_wgs84(map, taskmap_tif);
      const auto start_source = map.metadata().find("start_source");
      const bool source_known = start_source != map.metadata().end();
      // A --start with no station given is the one station too, the operator's own home base.
      const bool start_only = source_known && start_source->second.rfind("--start", 0) == 0 &&
                              map.metadata().count("stations") == 0;
      const bool home_base = !map.hasExplicitStations() ||
                             (map.stations().size() == 1 && source_known &&
                              (start_source->second.rfind("home base", 0) == 0 || start_only));
      const auto place = [&](grid::Cell cell) {
        const std::vector<grid::Cell>& stations = map.stations();
        const auto at = std::find(stations.begin(), stations.end(), cell);
        std::ostringstream text;
        if (home_base) {
          text << (start_only ? "start" : "home base");
        } else if (at != stations.end()) {
          text << "station " << (at - stations.begin()) + 1;
        } else if (cell == map.start()) {
          text << "start";
        } else {
          text << "row " << cell.row << ", col " << cell.col;
        }
        // Where the missions take off and land: the point given, not its cell's centre.
        const geo::LonLat ll = to_wgs84.toWgs84(geo::padOrCentre(map, cell));
        text << std::fixed << std::setprecision(6) << " (" << ll.lat << ", " << ll.lon << ")";
        return text.str();
      };
      md << "| sortie | take-off (lat, lon) | lands (lat, lon) | moves | sprayed cells | "
         << (si ? "litres" : "payload") << " | flight time (min) | energy" << (si ? " (Wh)" : "")
         << " | mission |\n|---|---|---|---|---|---|---|---|---|\n";
      for (std::size_t i = 0; i < sorties.size(); ++i) {
        const geo::SortieSummary& sortie = sorties[i];
        const std::vector<grid::RouteStep> steps(route.steps.begin() + sortie.first_step,
                                                 route.steps.begin() + sortie.last_step + 1);
        const grid::RouteMetrics m = planner::computeMetrics(map, steps, route.unreachable, model);
        md << "| " << sortie.index << " | " << place(sortie.takeoff) << " | "
           << (sortie.landing ? place(*sortie.landing) : std::string("in the field")) << " | "
           << sortie.moves << " | " << sortie.sprayed_cells << " | " << std::fixed
           << std::setprecision(1) << m.sprayed_l << " | " << m.flight_time_s / 60.0 << " | "
           << sortie.energy << " | ";
        if (i < missions.size()) {
          md << "`" << fs::path(missions[i]).filename().string() << "`";
          if (i < sortie_items.size()) md << " (" << sortie_items[i] << " items)";
        } else {
          md << "none";
        }
        md << " |\n";
      }
      md << std::fixed << std::setprecision(1) << "\nIn all: " << route.metrics.sorties
         << (route.metrics.sorties == 1 ? " sortie" : " sorties") << ", flight time "
         << route.metrics.flight_time_s / 60.0 << " min, " << route.metrics.sprayed_l
         << (si ? " litres" : " payload units") << " sprayed on " << std::setprecision(2)
         << map.hectares(route.metrics.covered) << " ha.";
      if (mission_turns) {
        md << " The missions fly " << *mission_turns << " turns (the route "
           << route.metrics.manoeuvres
           << "; a U-turn counts once): their sprayer-off stretches fly straight where that "
              "turns less.";
      }
      if (footprint) {
        std::string line = footprintLine(*footprint);
        line[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(line[0])));
        md << " " << line << ".";
      }
      md << "\n\n";
    }
    if (!flyable) {
      md << "**No mission was written: " << incompleteRouteMessage(route)
         << ".** Re-plan (a bigger battery or tank, another station), or run again with "
            "`--allow-incomplete` to export the partial route.\n\n";
    }
    md << "## Files\n\n";
    for (const std::string& f : written) {
      if (fs::exists(f, ec)) md << "- `" << fs::path(f).filename().string() << "`\n";
    }
    if (!summary_current) {
      grid::writeTextAtomically(path("summary.md"), md.str());
      book.done("summary", summary_signature, summary_inputs);
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    terminal.out << path("summary.md") << ": done in " << std::fixed << std::setprecision(1)
                 << seconds << " s" << std::defaultfloat
                 << (train_seconds > 0 ? " (training included)" : "") << "; outputs in "
                 << o->output_dir << "\n";
    if (route.status != grid::RouteStatus::Complete) {
      err << "hcpp run: " << incompleteRouteMessage(route)
          << (flyable ? " (missions written: --allow-incomplete)" : "; no mission written") << "\n";
      if (!flyable) return kExitPlanning;
    }
    return kExitOk;
  };
  return [o, job](Terminal& terminal) -> int {
    const fs::file_time_type started = fs::file_time_type::clock::now();
    try {
      return job(terminal);
    } catch (const InputProblems&) {
      throw;
    } catch (const InputError& e) {
      // A run refused before it replaced anything leaves an earlier run's route and missions in
      // the folder: say so, so that they are not flown as this command's.
      const std::string note = earlierRunNote(o->output_dir, started);
      if (note.empty()) throw;
      throw InputError(e.what() + note);
    }
  };
}

}  // namespace hcpp::cli
