// A run's signals and clocks: SIGINT/SIGTERM ask the run to stop at the next step boundary (RunOptions::
// catch_signals); a second one ends the process at once (the default action), as an impatient user expects.
#pragma once
#include <csignal>

namespace densus {

// Installs the handlers for the life of a run and puts the previous ones back.
class SignalGuard {
 public:
  explicit SignalGuard(bool on);
  ~SignalGuard();
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;

 private:
  bool on_;
  struct sigaction old_int_ {}, old_term_ {};
};

int pending_signal();               // the first signal caught since the guard was installed (0: none)
const char* signal_name(int sig);   // "SIGINT", "SIGTERM"
double process_cpu_seconds();       // CPU time of the whole process (every thread)

}  // namespace densus
