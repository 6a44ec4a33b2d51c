#include "cli/interrupt.h"

#include <csignal>

namespace hcpp::cli {

namespace {
std::atomic<bool> g_interrupted{false};

extern "C" void onInterrupt(int) {
  if (g_interrupted.exchange(true)) {
    std::signal(SIGINT, SIG_DFL);
    std::raise(SIGINT);
  }
}
}  // namespace

const std::atomic<bool>& interruptFlag() { return g_interrupted; }

InterruptGuard::InterruptGuard() {
  g_interrupted = false;
  std::signal(SIGINT, onInterrupt);
}

InterruptGuard::~InterruptGuard() { std::signal(SIGINT, SIG_DFL); }

}  // namespace hcpp::cli
