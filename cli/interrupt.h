#pragma once
// Ctrl-C (SIGINT) and SIGTERM (a scheduler's or `kill`'s polite stop) ask long work to stop
// cleanly: the first one raises a flag that planners, training loops and the task-map builder
// poll (they keep what they have done, as each command documents); a second one terminates as
// usual.
#include <atomic>

namespace hcpp::cli {

const std::atomic<bool>& interruptFlag();
// The exit status shells expect after the signal that raised the flag: 128 + its number (130
// for SIGINT, 143 for SIGTERM).
int interruptExitCode();
// Installs the SIGINT and SIGTERM handlers for the lifetime of the guard.
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
};

}  // namespace hcpp::cli
