#include "cli/interrupt.h"

#include <csignal>

namespace hcpp::cli {

namespace {
std::atomic<bool> g_interrupted{false};
std::atomic<int> g_signal{SIGINT};

extern "C" void onInterrupt(int signal) {
  if (g_interrupted.exchange(true)) {
    std::signal(signal, SIG_DFL);
    std::raise(signal);
    return;
  }
  g_signal = signal;
}
}  // namespace

const std::atomic<bool>& interruptFlag() { return g_interrupted; }

int interruptExitCode() { return 128 + g_signal.load(); }

InterruptGuard::InterruptGuard() {
  g_interrupted = false;
  g_signal = SIGINT;
  std::signal(SIGINT, onInterrupt);
  std::signal(SIGTERM, onInterrupt);
}

InterruptGuard::~InterruptGuard() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

}  // namespace hcpp::cli
