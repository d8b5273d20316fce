#include "kobito/runtime/stop_signals.hpp"

#include <fmt/format.h>

#include <csignal>
#include <cstdio>

namespace kobito::runtime {
namespace {

volatile std::sig_atomic_t g_signal = 0;

extern "C" void OnStopSignal(int signal) {
  g_signal = signal;
  // The next signal of either kind takes its default action: the process ends at once.
  struct sigaction fallback {};
  fallback.sa_handler = SIG_DFL;
  ::sigaction(SIGINT, &fallback, nullptr);
  ::sigaction(SIGTERM, &fallback, nullptr);
}

}  // namespace

StopSignals::StopSignals() {
  g_signal = 0;
  struct sigaction stop {};
  stop.sa_handler = OnStopSignal;
  sigemptyset(&stop.sa_mask);
  stop.sa_flags = SA_RESTART;  // a read or write the signal lands in goes on
  ::sigaction(SIGINT, &stop, &old_int_);
  ::sigaction(SIGTERM, &stop, &old_term_);
}

StopSignals::~StopSignals() {
  ::sigaction(SIGINT, &old_int_, nullptr);
  ::sigaction(SIGTERM, &old_term_, nullptr);
}

int StopSignal() { return g_signal; }

const char* StopSignalName() { return StopSignal() == SIGTERM ? "SIGTERM" : "SIGINT"; }

int StoppedExitCode() { return 128 + StopSignal(); }

int ReportStopped(std::string_view command, std::string_view outcome) {
  fmt::print(stderr, "{}: stopped by {}; {}\n", command, StopSignalName(), outcome);
  return StoppedExitCode();
}

}  // namespace kobito::runtime
