#include "app/run/interrupt.hpp"

#include <csignal>
#include <string>

namespace couette::app {

namespace {
volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_signal(int s) {
  if (g_signal != 0) {
    // Asked twice: the user wants out now.
    std::signal(s, SIG_DFL);
    std::raise(s);
    return;
  }
  g_signal = s;
}
} // namespace

Interrupted::Interrupted(int s)
    : std::runtime_error(std::string("interrupted by ") + (s == SIGINT    ? "SIGINT"
                                                           : s == SIGTERM ? "SIGTERM"
                                                                          : "a signal")),
      signal(s) {}

void install_interrupt_handlers() {
  struct sigaction sa = {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0; // no SA_RESTART: a blocking write returns EINTR and is retried by the writer
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int interrupt_signal() { return g_signal; }

void check_interrupt() {
  if (g_signal != 0) throw Interrupted(g_signal);
}

} // namespace couette::app
