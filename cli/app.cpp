#include "cli/app.h"

#include <CLI/CLI.hpp>
#include <cpl_error.h>
#include <cpl_conv.h>
#include <cpl_string.h>

#include <exception>
#include <iostream>
#include <string>

#include "cli/exit_codes.h"
#include "cli/interrupt.h"
#include "cli/version.h"
#include "grid/errors.h"

namespace hcpp::cli {

namespace {

// Every subcommand, in the order `hcpp --help` lists them; a new cmd_*.cpp adds its registrar
// here (and to cli/app.h).
const CommandRegistrar kCommands[] = {
    &registerInfoCommand,
    &registerTaskMapCommand,
    &registerPlanCommand,
    &registerTrainCommand,
    &registerConfigCommand,
    &registerCompareCommand,
    &registerRunCommand,
    &registerSensitivityCommand,
    &registerRenderCommand,
    &registerExportCommand,
    &registerGenerateCommand,
};

// Length of the valid UTF-8 sequence at text[i], or 0 (RFC 3629: no overlong forms, no
// surrogates, nothing above U+10FFFF).
std::size_t utf8SequenceLength(const std::string& text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char lead = byte(i);
  std::size_t length = 0;
  unsigned char low = 0x80, high = 0xbf;  // allowed range of the second byte
  if (lead >= 0xc2 && lead <= 0xdf) {
    length = 2;
  } else if (lead >= 0xe0 && lead <= 0xef) {
    length = 3;
    if (lead == 0xe0) low = 0xa0;
    if (lead == 0xed) high = 0x9f;
  } else if (lead >= 0xf0 && lead <= 0xf4) {
    length = 4;
    if (lead == 0xf0) low = 0x90;
    if (lead == 0xf4) high = 0x8f;
  } else {
    return 0;
  }
  if (i + length > text.size()) return 0;
  if (byte(i + 1) < low || byte(i + 1) > high) return 0;
  for (std::size_t k = 2; k < length; ++k) {
    if (byte(i + k) < 0x80 || byte(i + k) > 0xbf) return 0;
  }
  return length;
}

// Error messages quote what the user typed (paths, values). They are printed on one line, and
// control bytes (a NUL, an escape sequence) and invalid UTF-8 in them, which would garble or
// drive the terminal, are shown as \xNN.
std::string oneLine(const std::string& message) {
  std::string line;
  line.reserve(message.size());
  for (std::size_t i = 0; i < message.size();) {
    const unsigned char c = static_cast<unsigned char>(message[i]);
    if (c == '\n' || c == '\r' || c == '\t') {
      line += ' ';
      ++i;
    } else if (c >= 0x20 && c < 0x7f) {
      line += static_cast<char>(c);
      ++i;
    } else if (const std::size_t n = c >= 0x80 ? utf8SequenceLength(message, i) : 0; n > 0) {
      line.append(message, i, n);
      i += n;
    } else {
      static const char* hex = "0123456789abcdef";
      line += "\\x";
      line += hex[c >> 4];
      line += hex[c & 15];
      ++i;
    }
  }
  return line;
}

}  // namespace

int runHcpp(int argc, const char* const* argv, Terminal& terminal) {
  // GDAL, PROJ and GEOS report through CPLError, whose default handler prints "ERROR 1: ..." and
  // "GEOS warning" lines. What matters reaches the user in our own one-line messages (the
  // libraries read CPLGetLastErrorMsg into their exceptions), so the raw lines only show when
  // debugging GDAL (CPL_DEBUG=ON).
  if (!CPLTestBool(CPLGetConfigOption("CPL_DEBUG", "NO"))) CPLSetErrorHandler(CPLQuietErrorHandler);
  CLI::App app{"hcpp: prioritised spray routes for agricultural UAVs from canopy chlorophyll "
               "rasters.\nExit codes: 0 ok, 1 usage error, 2 input/output error, "
               "3 planning failed (incomplete routes too), 4 internal error, 130 interrupted "
               "(143 for SIGTERM).",
               "hcpp"};
  app.set_version_flag("--version", std::string("hcpp ") + kVersion);
  app.require_subcommand(1);
  app.fallthrough(false);

  std::vector<std::pair<CLI::App*, CommandRunner>> runners;
  for (CommandRegistrar registrar : kCommands) {
    CommandRunner runner = registrar(app);
    runners.emplace_back(app.get_subcommands({}).back(), std::move(runner));
  }

  // CLI11 reads an unknown first word as a stray argument and says a subcommand is required.
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    std::string names;
    for (const auto& [command, runner] : runners) {
      known = known || command->get_name() == argv[1];
      names += (names.empty() ? "" : ", ") + command->get_name();
    }
    if (!known) {
      terminal.err << "hcpp: '" << oneLine(argv[1]) << "' is not a command; choose one of " << names
                   << " (see hcpp --help)\n";
      return kExitUsage;
    }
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
    // Name the subcommand the arguments were for, when it was recognised.
    std::string name = "hcpp";
    for (const CLI::App* sub : app.get_subcommands()) name += " " + sub->get_name();
    terminal.err << name << ": " << oneLine(e.what()) << " (see " << name << " --help)\n";
    return kExitUsage;
  }

  for (auto& [command, runner] : runners) {
    if (!command->parsed()) continue;
    try {
      const int code = runner(terminal);
      // However a command ends after Ctrl-C or SIGTERM (it keeps what it did), the shell hears
      // 130 or 143; one that finished before it saw the signal says so.
      if (interruptFlag().load() && code == kExitOk) {
        terminal.err << "hcpp " << command->get_name()
                     << ": interrupted after the work was done; every output is complete\n";
      }
      return interruptFlag().load() ? interruptExitCode() : code;
    } catch (const CLI::ParseError& e) {
      terminal.err << "hcpp " << command->get_name() << ": " << oneLine(e.what()) << "\n";
      return kExitUsage;
    } catch (const InputProblems& e) {
      for (const std::string& problem : e.problems()) {
        terminal.err << "hcpp " << command->get_name() << ": " << oneLine(problem) << "\n";
      }
      return kExitIo;
    } catch (const InputError& e) {
      terminal.err << "hcpp " << command->get_name() << ": " << oneLine(e.what()) << "\n";
      // Work cancelled by the signal ends in an error of its own ("cancelled by the user").
      return interruptFlag().load() ? interruptExitCode() : kExitIo;
    } catch (const PlanningError& e) {
      terminal.err << "hcpp " << command->get_name() << ": " << oneLine(e.what()) << "\n";
      return kExitPlanning;
    } catch (const std::exception& e) {
      terminal.err << "hcpp " << command->get_name() << ": internal error (a bug; please report "
                   << "it with the command): " << oneLine(e.what()) << "\n";
      return kExitInternal;
    }
  }
  return kExitUsage;
}

}  // namespace hcpp::cli
