#include "solve/resumable_training.h"

#include <filesystem>
#include <system_error>

#include "grid/errors.h"

namespace fs = std::filesystem;

namespace hcpp::solve {

std::string resumeProblem(const planner::rl::TrainRequest& request) {
  try {
    return planner::rl::resumeMismatch(request);
  } catch (const InputError& e) {
    return e.what();
  }
}

planner::rl::TrainResult resumableTraining(planner::rl::TrainRequest request,
                                           const ResumeBook& book, const std::string& run_name,
                                           const ResumeKey& key, const planner::StopCondition& stop,
                                           const planner::rl::TrainCallbacks& callbacks) {
  request.checkpoint_path = request.model_path + ".ckpt";
  request.resume_path.clear();
  const std::string training = run_name + "#training";
  if (book.upToDate(training, key.signature, key.inputs, {request.checkpoint_path})) {
    request.resume_path = request.checkpoint_path;
    // The book vouches for the settings; this guards against a checkpoint another process
    // wrote over (it reads only the file's metadata).
    const std::string mismatch = resumeProblem(request);
    if (!mismatch.empty()) request.resume_path.clear();
  }
  std::error_code ec;
  if (request.resume_path.empty()) {
    fs::remove(request.checkpoint_path, ec);
    book.done(training, key.signature, key.inputs);
  }
  planner::rl::TrainResult result = planner::rl::train(request, stop, callbacks);
  if (!result.interrupted) fs::remove(request.checkpoint_path, ec);
  return result;
}

}  // namespace hcpp::solve
