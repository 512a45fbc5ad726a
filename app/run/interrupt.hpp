#pragma once
// Ctrl-C and SIGTERM during a long command: the handler only records the signal; the stepping
// loops look at it between chunks of steps, save a checkpoint, write summary.json with
// "status": "interrupted" and the command exits 128 + the signal (130, 143), as shells expect.
#include <stdexcept>

namespace couette::app {

// Installs the handlers for SIGINT and SIGTERM (a second signal of either kind kills at once).
void install_interrupt_handlers();
// The signal received, or 0.
int interrupt_signal();
// Throws Interrupted when a signal was received.
void check_interrupt();

struct Interrupted : std::runtime_error {
  int signal;
  explicit Interrupted(int s);
  int exit_code() const { return 128 + signal; }
};

} // namespace couette::app
