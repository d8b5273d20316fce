// SIGINT (Ctrl-C) and SIGTERM (kill, a systemd stop) ask a long command (sim, demo, run, replay,
// track, experiment forces, calibrate camera's capture) to stop at its next safe point - between
// ticks, frames or runs - instead of where the signal lands, so that what it writes is finished:
// a state log, pose log or tag track ends at its last whole record (README "Commands"). One
// mechanism for every command: the command holds a StopSignals from its first line and polls
// StopRequested() at its safe points. A second signal ends the process at once (the default
// action), for a command that does not stop soon enough.
#pragma once

#include <signal.h>

#include <string_view>

namespace kobito::runtime {

class StopSignals {
 public:
  StopSignals();   // installs the handlers and forgets an earlier request
  ~StopSignals();  // restores the handlers there were
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

// The signal that asked to stop (SIGINT or SIGTERM); 0 while none has.
int StopSignal();
inline bool StopRequested() { return StopSignal() != 0; }
// "SIGINT" or "SIGTERM": the signal that asked to stop.
const char* StopSignalName();

// The exit code of a command that a signal stopped: 128 + the signal (130 for SIGINT, 143 for
// SIGTERM), what a shell reports for a process the signal ended.
int StoppedExitCode();

// Prints "COMMAND: stopped by SIGINT; OUTCOME" to stderr and returns StoppedExitCode().
int ReportStopped(std::string_view command, std::string_view outcome);

}  // namespace kobito::runtime
