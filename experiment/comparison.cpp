#include "experiment/comparison.h"

#include <filesystem>
#include <map>
#include <optional>
#include <system_error>

#include "grid/atomic_file.h"
#include "grid/errors.h"
#include "planner/coverage_bound.h"
#include "solve/resumable_training.h"
#include "solve/resume_book.h"
#include "solve/solve.h"

namespace fs = std::filesystem;

namespace hcpp::experiment {

std::string mapStem(const std::string& map_path) {
  return fs::path(map_path).stem().string();
}

namespace {

// The one (map, algorithm, seed) run: kept from the book, skipped, or trained and solved.
enum class RunOutcome { Kept, Skipped, Finished, Interrupted };

struct OneRun {
  const ComparisonRequest& request;
  const solve::ResumeBook& book;
  const planner::StopCondition& stop;
  const ComparisonCallbacks& callbacks;

  RunOutcome operator()(std::size_t m, const AlgoEntry& entry, int seed, const RunKey& key,
                        std::vector<RunRecord>& finished) const {
    const fs::path out(request.output_dir);
    const std::string& map_path = request.map_paths[m];
    const std::string tag = key.map_stem + "__" + entry.label + "__s" + std::to_string(seed);
    const fs::path run_file = out / "runs" / (tag + ".json");
    const std::string model_path =
        (out / "models" /
         (key.map_stem + "__" + entry.planner + "__s" + std::to_string(seed) + ".pt"))
            .string();
    solve::SolveRequest solve_request;
    solve_request.map = request.maps[m];
    solve_request.map_path = map_path;
    solve_request.algorithm = entry.planner;
    solve_request.settings = request.planner;
    solve_request.settings_tree = request.settings_tree;
    solve_request.seed = static_cast<std::uint64_t>(seed);
    const bool learned = planner::isLearnedPlanner(entry.planner);
    if (learned) {
      solve_request.options.model_path = model_path;
      solve_request.options.beam_width = entry.search.beam_width;
      solve_request.options.rollout_candidates = entry.search.rollout_candidates;
    }
    const std::string init_path = initModel(entry.planner);
    // Only a run of the same map, settings (the budget, training.steps, among them), seed and
    // starting model, and for a learned one with no newer model, stands in for this one.
    const solve::ResumeKey resume_key = solve::resumeKey(solve_request, init_path);
    if (book.upToDate(tag, resume_key.signature, resume_key.inputs, {run_file.string()})) {
      // A record damaged since it was written (cut short, edited by hand) is run again.
      std::optional<RunRecord> kept;
      try {
        kept = runRecordFromJson(nlohmann::json::parse(grid::readTextFile(run_file.string())),
                                 run_file.string());
      } catch (const std::exception&) {
        // left empty: the run below writes a fresh record
      }
      if (kept) {
        finished.push_back(std::move(*kept));
        if (callbacks.run_kept) callbacks.run_kept(key);
        return RunOutcome::Kept;
      }
    }
    if (request.only_finished) {
      if (callbacks.run_skipped) callbacks.run_skipped(key);
      return RunOutcome::Skipped;
    }
    RunRecord record;
    if (learned && !entry.search.any()) {
      if (!train(m, entry, seed, model_path, tag, resume_key, record)) {
        if (callbacks.run_interrupted) callbacks.run_interrupted(key, true);
        return RunOutcome::Interrupted;
      }
    } else if (learned) {
      std::error_code ec;
      if (!fs::exists(model_path, ec)) {
        // The plain entry's run of this seed, listed before this one, writes the model.
        throw InputError(model_path + ": no model of " + entry.planner + " for " + entry.label +
                         "; list " + entry.planner + " before it in --algos");
      }
    }
    solve::SolveResult solved = solve::solve(solve_request, stop);
    if (solved.interrupted) {
      if (callbacks.run_interrupted) callbacks.run_interrupted(key, false);
      return RunOutcome::Interrupted;
    }
    record.route = std::move(solved.plan.route);
    grid::writeTextAtomically(run_file.string(), runRecordToJson(record).dump() + "\n");
    book.done(tag, resume_key.signature, resume_key.inputs);
    if (callbacks.run_finished) callbacks.run_finished(key, record);
    finished.push_back(std::move(record));
    return RunOutcome::Finished;
  }

  std::string initModel(const std::string& planner_name) const {
    const auto found = request.init_models.find(planner_name);
    return found == request.init_models.end() ? "" : found->second;
  }

  // Trains the model the row (and its search rows) plan with; false when interrupted (its
  // checkpoint then lets the next comparison go on: solve/resumable_training.h).
  bool train(std::size_t m, const AlgoEntry& entry, int seed, const std::string& model_path,
             const std::string& tag, const solve::ResumeKey& resume_key, RunRecord& record) const {
    planner::rl::TrainRequest train_request;
    train_request.map = request.maps[m];
    train_request.map_path = request.map_paths[m];
    train_request.planner = request.planner;
    train_request.observation = request.observation;
    train_request.rl = request.rl;
    train_request.algorithm = planner::rl::parseAlgorithm(entry.planner);
    train_request.seed = static_cast<std::uint64_t>(seed);
    train_request.model_path = model_path;
    train_request.init_path = initModel(entry.planner);
    if (!request.eval_every.empty()) train_request.eval_every = request.eval_every[m];
    planner::rl::TrainCallbacks train_callbacks;
    train_callbacks.progress = callbacks.training_progress;
    const planner::rl::TrainResult trained = solve::resumableTraining(
        std::move(train_request), book, tag, resume_key, stop, train_callbacks);
    record.train_seconds = trained.total_seconds;
    if (trained.interrupted) return false;
    // The whole curve, the episodes before a resume among them.
    for (const planner::rl::EpisodeRecord& e : trained.history) {
      record.curve_steps.push_back(static_cast<double>(e.end_step));
      record.curve_rewards.push_back(e.reward);
    }
    return true;
  }
};

}  // namespace

ComparisonResult runComparison(const ComparisonRequest& request, const planner::StopCondition& stop,
                               const ComparisonCallbacks& callbacks) {
  if (request.maps.size() != request.map_paths.size()) {
    throw InputError("compare: one path per map is needed");
  }
  // The one resume rule; processes that share the folder share the book.
  const solve::ResumeBook book((fs::path(request.output_dir) / "runs" / "run_state.json").string());
  const OneRun run{request, book, stop, callbacks};
  ComparisonResult result;
  result.total = static_cast<int>(request.maps.size() * request.algos.size()) * request.seeds;
  // finished[map][algo label] = one record per finished seed
  std::vector<std::map<std::string, std::vector<RunRecord>>> finished(request.maps.size());
  for (std::size_t m = 0; m < request.maps.size() && !result.interrupted; ++m) {
    for (const AlgoEntry& entry : request.algos) {
      for (int seed = 0; seed < request.seeds && !result.interrupted; ++seed) {
        RunKey key;
        key.index = ++result.visited;
        key.total = result.total;
        key.map_stem = mapStem(request.map_paths[m]);
        key.algo = entry.label;
        key.seed = seed;
        if (callbacks.run_started) callbacks.run_started(key);
        const RunOutcome outcome = run(m, entry, seed, key, finished[m][entry.label]);
        result.interrupted = outcome == RunOutcome::Interrupted;
        if (outcome == RunOutcome::Skipped) ++result.skipped;
      }
      if (result.interrupted) break;
    }
  }
  for (std::size_t m = 0; m < request.maps.size(); ++m) {
    MapResults map;
    map.map_path = request.map_paths[m];
    const planner::CoverageBound bound = planner::coverageBound(*request.maps[m]);
    map.min_moves = bound.min_moves;
    map.max_efficiency = bound.maxEfficiency();
    for (const AlgoEntry& entry : request.algos) {
      const auto found = finished[m].find(entry.label);
      if (found == finished[m].end() || found->second.empty()) continue;
      map.rows.push_back({entry.label, found->second});
    }
    result.maps.push_back(std::move(map));
  }
  return result;
}

}  // namespace hcpp::experiment
