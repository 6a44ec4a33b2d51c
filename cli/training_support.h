#pragma once
// What `train`, `run`, `compare` and `sensitivity` share about training: the request built from
// the settings tree, and progress printed a line (or a mark) per tenth of the run.
#include <cstdint>
#include <exception>
#include <functional>
#include <iosfwd>
#include <ostream>
#include <string>
#include <vector>

#include "cli/settings_tree.h"
#include "planner/rl/trainer.h"

namespace hcpp::cli {

planner::rl::TrainRequest makeTrainRequest(const AllSettings& settings, const grid::TaskMap* map,
                                           const std::string& map_path, const std::string& algo,
                                           std::uint64_t seed, long steps,
                                           const std::string& model_path);

// What a fine-tune (--init of train and run) trains with unless --config or --set say otherwise:
// the settings docs/benchmarks.md measured ("Fine-tuning"). The training defaults are for a
// model that starts from nothing: 60 000 steps, epsilon from 1 and a learning rate of 1e-3 would
// spend most of the run walking the starting policy off what it already does well.
const std::vector<std::string>& fineTuneDefaults();
// `settings` with the fine-tune defaults as its command defaults when `init` (--init) is given.
SettingsOptions withFineTuneDefaults(SettingsOptions settings, const std::string& init);
// The same as one line for --help: "training.steps=10000, training.eps_max=0.2, ...".
std::string fineTuneDefaultsText();
// A fine-tune's steps between greedy evaluations (--eval-every) on one map: 500 on a map up to
// 24 cells a side (the shipped model's trained_for, where an evaluation takes well under a
// second), else the 2000 of a training from scratch (a field-scale evaluation plans the whole
// field, seconds each). A fine-tune's best policy is often one it passes through between two
// evaluations: every 500 steps found 135 steps on an unseen map where every 2000 kept the
// start's 154 (docs/benchmarks.md). The evaluations do not touch the training.
int fineTuneEvalEvery(const grid::TaskMap& map);
// fineTuneEvalEvery's rule for --help: "on maps up to 24 cells a side an evaluation every 500
// steps".
std::string fineTuneEvalText();

// `--init` as given ("" for none), "general" or a model file, as the model file to start from:
// "general" is the shipped model of `algo`. Throws CLI::ValidationError when none is shipped
// and InputError when the file is not there.
std::string initModelPath(const std::string& init, const std::string& algo);

// Progress for logs as well as terminals: "0%..10%.." marks, or with `lines` one line per tenth
// with steps/s, ETA and the best greedy efficiency so far.
std::function<void(const planner::rl::TrainProgress&)> tenthsProgress(std::ostream& err,
                                                                      bool lines);

// For a progress line left open ("[3/9] name: ..." while a run works): when an error leaves the
// scope, the line is ended with "failed", so the error's own line, printed by main, stands alone.
class ProgressLineOnError {
 public:
  explicit ProgressLineOnError(std::ostream& err) : err_(err) {}
  ProgressLineOnError(const ProgressLineOnError&) = delete;
  ProgressLineOnError& operator=(const ProgressLineOnError&) = delete;
  ~ProgressLineOnError() {
    if (std::uncaught_exceptions() > exceptions_) err_ << "failed\n";
  }

 private:
  std::ostream& err_;
  int exceptions_ = std::uncaught_exceptions();
};

}  // namespace hcpp::cli
