#pragma once
// The `hcpp` command: a thin layer that parses the command line, calls the library, prints, and
// maps exceptions to exit codes. Each subcommand lives in its own cmd_*.cpp.
#include <functional>
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

#include "grid/errors.h"

namespace CLI {
class App;
}

namespace hcpp::cli {

// Thrown by a command that found several independent problems in one input (`config check`):
// each is printed as its own error line, and the exit code is that of an InputError.
class InputProblems : public InputError {
 public:
  explicit InputProblems(std::vector<std::string> problems)
      : InputError(problems.empty() ? "" : problems.front()), problems_(std::move(problems)) {}
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  std::vector<std::string> problems_;
};

// Where a command prints. Tests pass string streams; main passes std::cout / std::cerr.
struct Terminal {
  std::ostream& out;
  std::ostream& err;
};

// Each subcommand registers its options on `app` and returns the function that runs it after
// parsing. The function returns an exit code or throws (InputError -> 2, PlanningError -> 3,
// CLI::ValidationError -> 1).
using CommandRunner = std::function<int(Terminal&)>;
using CommandRegistrar = CommandRunner (*)(CLI::App& app);

CommandRunner registerInfoCommand(CLI::App& app);
CommandRunner registerTaskMapCommand(CLI::App& app);
CommandRunner registerPlanCommand(CLI::App& app);
CommandRunner registerTrainCommand(CLI::App& app);
CommandRunner registerConfigCommand(CLI::App& app);
CommandRunner registerCompareCommand(CLI::App& app);
CommandRunner registerRunCommand(CLI::App& app);
CommandRunner registerSensitivityCommand(CLI::App& app);
CommandRunner registerRenderCommand(CLI::App& app);
CommandRunner registerExportCommand(CLI::App& app);
CommandRunner registerGenerateCommand(CLI::App& app);

// Parses argv and runs the chosen subcommand; returns the process exit code.
int runHcpp(int argc, const char* const* argv, Terminal& terminal);

}  // namespace hcpp::cli
