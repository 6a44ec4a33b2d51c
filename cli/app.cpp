#include "cli/app.h"

#include <CLI/CLI.hpp>

#include <exception>
#include <iostream>
#include <string>

#include "cli/exit_codes.h"
#include "cli/version.h"
#include "grid/errors.h"

namespace hcpp::cli {

namespace {

// Later commands (taskmap, plan, train, export, render, compare, sensitivity, run, config) add
// themselves here as they are built.
const CommandRegistrar kCommands[] = {
    &registerInfoCommand,
    &registerTaskmapCommand,
    &registerPlanCommand,
    &registerTrainCommand,
    &registerConfigCommand,
    &registerCompareCommand,
    &registerRunCommand,
    &registerSensitivityCommand,
    &registerRenderCommand,
    &registerExportCommand,
};

std::string oneLine(std::string message) {
  for (char& c : message) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return message;
}

}  // namespace

int runHcpp(int argc, const char* const* argv, Terminal& terminal) {
  CLI::App app{"hcpp: prioritised spray routes for agricultural UAVs from canopy chlorophyll "
               "rasters.\nExit codes: 0 ok, 1 usage error, 2 input/output error, "
               "3 planning failed.",
               "hcpp"};
  app.set_version_flag("--version", std::string("hcpp ") + kVersion);
  app.require_subcommand(1);
  app.fallthrough(false);

  std::vector<std::pair<CLI::App*, CommandRunner>> runners;
  for (CommandRegistrar registrar : kCommands) {
    CommandRunner runner = registrar(app);
    runners.emplace_back(app.get_subcommands({}).back(), std::move(runner));
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    terminal.out << app.help();
    return kExitOk;
  } catch (const CLI::CallForAllHelp&) {
    terminal.out << app.help("", CLI::AppFormatMode::All);
    return kExitOk;
  } catch (const CLI::CallForVersion&) {
    terminal.out << "hcpp " << kVersion << "\n";
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    terminal.err << "hcpp: " << oneLine(e.what()) << " (see hcpp --help)\n";
    return kExitUsage;
  }

  for (auto& [command, runner] : runners) {
    if (!command->parsed()) continue;
    try {
      return runner(terminal);
    } catch (const CLI::ParseError& e) {
      terminal.err << "hcpp " << command->get_name() << ": " << oneLine(e.what()) << "\n";
      return kExitUsage;
    } catch (const InputError& e) {
      terminal.err << "hcpp " << command->get_name() << ": " << oneLine(e.what()) << "\n";
      return kExitIo;
    } catch (const PlanningError& e) {
      terminal.err << "hcpp " << command->get_name() << ": " << oneLine(e.what()) << "\n";
      return kExitPlanning;
    } catch (const std::exception& e) {
      terminal.err << "hcpp " << command->get_name() << ": internal error: " << oneLine(e.what())
                   << "\n";
      return kExitPlanning;
    }
  }
  return kExitUsage;
}

}  // namespace hcpp::cli
