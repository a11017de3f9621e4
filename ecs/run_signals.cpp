#include "ecs/run_signals.hpp"

#include <unistd.h>

#include <atomic>
#include <ctime>

namespace densus {
namespace {
// Two signals may be handled at once on two threads: the count decides which one is the second.
volatile std::sig_atomic_t g_signal = 0;
std::atomic<int> g_signals{0};
static_assert(std::atomic<int>::is_always_lock_free, "a lock-free atomic is async-signal-safe");

extern "C" void on_signal(int sig) {
  if (g_signals.fetch_add(1) > 0) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_signal = sig;
  const char msg[] = "\ndensus: stopping after this step, saving the state (a second Ctrl-C quits at once)\n";
  [[maybe_unused]] const auto n = ::write(2, msg, sizeof msg - 1);
}
}  // namespace

SignalGuard::SignalGuard(bool on) : on_(on) {
  if (!on_) return;
  g_signal = 0;
  g_signals = 0;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);  // one handler at a time: a SIGTERM right after a SIGINT is the second signal
  sigaddset(&sa.sa_mask, SIGINT);
  sigaddset(&sa.sa_mask, SIGTERM);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, &old_int_);
  sigaction(SIGTERM, &sa, &old_term_);
}

SignalGuard::~SignalGuard() {
  if (!on_) return;
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
}

int pending_signal() { return g_signal; }

const char* signal_name(int sig) { return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a signal"; }

double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

}  // namespace densus
