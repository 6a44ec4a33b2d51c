#pragma once

namespace hcpp::cli {

// The `hcpp` exit codes, documented in `hcpp --help` and docs/usage.md.
enum ExitCode : int {
  kExitOk = 0,
  kExitUsage = 1,     // bad command line: unknown option, missing argument, value out of range
  kExitIo = 2,        // an input file is missing or unusable, or an output cannot be written
  kExitPlanning = 3,  // inputs fine, but planning or training failed (an incomplete route too)
  kExitInternal = 4,  // a bug: an unexpected exception inside hcpp
  kExitInterrupted = 130,  // Ctrl-C (SIGTERM: 143): work so far kept where the command says
};

}  // namespace hcpp::cli
