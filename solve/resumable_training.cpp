#include "solve/resumable_training.h"

#include <filesystem>
#include <system_error>

#include "grid/errors.h"

namespace fs = std::filesystem;

namespace hcpp::solve {

namespace {

// Why request.resume_path cannot continue `request` (planner::rl::resumeMismatch, with a file
// that is no checkpoint as one more reason); "" when it can.
std::string resumeProblem(const planner::rl::TrainRequest& request) {
  try {
    return planner::rl::resumeMismatch(request);
  } catch (const InputError& e) {
    return e.what();
  }
}

}  // namespace

std::string checkpointPathFor(const std::string& model_path) {
  return model_path + ".ckpt";
}

planner::rl::TrainResult resumableTraining(
    planner::rl::TrainRequest request, const ResumeBook& book, const std::string& run_name,
    const ResumeKey& key, const planner::StopCondition& stop,
    const planner::rl::TrainCallbacks& callbacks,
    const std::function<void(const std::string&)>& not_resumed) {
  request.checkpoint_path = checkpointPathFor(request.model_path);
  request.resume_path.clear();
  std::error_code ec;
  const bool checkpoint_there = fs::exists(request.checkpoint_path, ec);
  const std::string training = run_name + "#training";
  std::string why;
  if (book.upToDate(training, key.signature, key.inputs, {request.checkpoint_path})) {
    request.resume_path = request.checkpoint_path;
    // The book vouches for the settings; this guards against a checkpoint another process
    // wrote over (it reads only the file's metadata).
    why = resumeProblem(request);
    if (!why.empty()) request.resume_path.clear();
  } else if (checkpoint_there) {
    // A checkpoint's own training settings win over the request's on a resume, so one made
    // under other settings (or inputs) must not go on as if it were this run's.
    why = request.checkpoint_path + " was made with other settings or inputs";
  }
  if (not_resumed && checkpoint_there && request.resume_path.empty()) not_resumed(why);
  if (request.resume_path.empty()) {
    fs::remove(request.checkpoint_path, ec);
    book.done(training, key.signature, key.inputs);
  }
  planner::rl::TrainResult result = planner::rl::train(request, stop, callbacks);
  if (!result.interrupted) fs::remove(request.checkpoint_path, ec);
  return result;
}

}  // namespace hcpp::solve
