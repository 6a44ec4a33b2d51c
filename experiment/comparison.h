#pragma once
// The experiment of `hcpp compare` (the paper's Table 5 and Figures 5-8): every algorithm on
// every map over seeds 0..N-1. A classical planner plans; a learned one trains, then plans
// greedily, each run through the one solve pipeline (solve/solve.h). Each finished run is kept
// in OUT/runs/ and reused by the one resume rule (solve/resume_book.h), so an interrupted
// comparison resumes where it stopped; a learned run's training checkpoints next to its model
// (OUT/models/*.pt.ckpt) and goes on from there under the same inputs and settings. Library code:
// it throws and never prints; progress goes through the callbacks.
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiment/run_record.h"
#include "grid/task_map.h"
#include "planner/observation.h"
#include "planner/planner.h"
#include "planner/rl/rl_settings.h"
#include "planner/rl/trainer.h"
#include "planner/settings.h"

namespace hcpp::experiment {

// One row of the comparison, e.g. "moe-d3qn+beam:8": a learned planner planned with a search
// (beam or rollout). Such a row plans with the model of the plain row's run (listed before it:
// same map, seed, settings and budget), so one training serves both rows.
struct AlgoEntry {
  std::string label;    // as listed: the row's name and its run files' tag
  std::string planner;  // a registered planner
  planner::PlanSearch search;  // none: the plain row
};

// The rows of one map: its coverage bound and, per algorithm in the order listed, the runs that
// finished (kept or new), in seed order. An algorithm with no finished run has no row.
struct AlgoRuns {
  std::string algo;
  std::vector<RunRecord> runs;
};
struct MapResults {
  std::string map_path;
  int min_moves = 0;          // planner::coverageBound(map)
  double max_efficiency = 0;  // ... its maxEfficiency()
  std::vector<AlgoRuns> rows;
};

struct ComparisonRequest {
  std::vector<const grid::TaskMap*> maps;  // validated (TaskMap::validate)
  std::vector<std::string> map_paths;      // one per map: recorded, and named in the tables
  std::vector<AlgoEntry> algos;
  int seeds = 3;
  planner::PlannerSettings planner;
  planner::ObservationSettings observation;
  planner::rl::RlSettings rl;  // network.*, training.* (training.steps is the budget)
  nlohmann::json settings_tree = nlohmann::json::object();  // the whole tree: each route's
  std::string output_dir;  // holds runs/ and models/ (created by the caller)
  // Per learned planner, the model its rows are fine-tuned from (`hcpp compare --init`); a
  // planner not listed trains from nothing. The file is part of each run's signature and one of
  // its inputs, so a run tuned from another (or a newer) model is not kept.
  std::map<std::string, std::string> init_models;
  // Per map, the steps between its trainings' greedy evaluations; empty: the trainer's default.
  std::vector<int> eval_every;
  bool only_finished = false;  // run nothing: only the runs already kept count
};

// Which run a callback is about: the index-th of `total`, counting from 1.
struct RunKey {
  int index = 0;
  int total = 0;
  std::string map_stem;
  std::string algo;  // the row's label
  int seed = 0;
};

struct ComparisonCallbacks {
  std::function<void(const RunKey&)> run_started;
  std::function<void(const RunKey&)> run_kept;     // an earlier run stands in for it
  std::function<void(const RunKey&)> run_skipped;  // not kept, and only_finished
  std::function<void(const planner::rl::TrainProgress&)> training_progress;
  std::function<void(const RunKey&, const RunRecord&)> run_finished;  // new, and written
  // The stop condition ended the comparison in this run, in its training or in its planning.
  std::function<void(const RunKey&, bool in_training)> run_interrupted;
};

struct ComparisonResult {
  std::vector<MapResults> maps;  // one per request map, also when interrupted before it
  int total = 0;                 // map x algorithm x seed runs asked for
  int visited = 0;               // runs started, the interrupted one included
  int skipped = 0;               // runs with no finished record left out (only_finished)
  bool interrupted = false;
};

// "sample/two_level.map" -> "two_level": the name of a map in file names and figure titles.
std::string mapStem(const std::string& map_path);

// Runs (or keeps) every run in map, algorithm, seed order and stops at the first interrupted
// one. Throws InputError for a beam row without its plain row's model, and whatever training,
// solving or the file writers throw.
ComparisonResult runComparison(const ComparisonRequest& request, const planner::StopCondition& stop,
                               const ComparisonCallbacks& callbacks = {});

}  // namespace hcpp::experiment
