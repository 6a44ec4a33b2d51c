#pragma once
// A training that an interrupted compare or sensitivity goes on with when run again: it
// checkpoints next to its model, and the book records what it trains (the run's signature and
// inputs), so only a run again with the same inputs and settings resumes from the checkpoint;
// anything else trains from the start. Library code: it throws and never prints.
#include <functional>
#include <string>

#include "planner/rl/trainer.h"
#include "solve/resume_book.h"
#include "solve/solve.h"

namespace hcpp::solve {

// Where resumableTraining keeps the checkpoint of the training that writes `model_path`.
std::string checkpointPathFor(const std::string& model_path);

// Trains `request` (its checkpoint_path and resume_path are set here: checkpointPathFor) as the
// book's entry `run_name`#training. The checkpoint is removed once the training ends. When a
// checkpoint was there but is not taken up, `not_resumed` (if set) hears why before the training
// starts.
planner::rl::TrainResult resumableTraining(
    planner::rl::TrainRequest request, const ResumeBook& book, const std::string& run_name,
    const ResumeKey& key, const planner::StopCondition& stop,
    const planner::rl::TrainCallbacks& callbacks,
    const std::function<void(const std::string&)>& not_resumed = {});

}  // namespace hcpp::solve
