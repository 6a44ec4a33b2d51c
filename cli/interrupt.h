#pragma once
// Ctrl-C asks long work to stop cleanly: the first SIGINT raises a flag that planners and
// training loops poll (they keep what they have done); a second one terminates as usual.
#include <atomic>

namespace hcpp::cli {

const std::atomic<bool>& interruptFlag();
// Installs the SIGINT handler for the lifetime of the guard.
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
};

}  // namespace hcpp::cli
