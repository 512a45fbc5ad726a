#pragma once
// Progress of a long command on stderr, and the wall clock it is measured with.
#include <chrono>
#include <cmath>
#include <string>

namespace couette::app {

using Clock = std::chrono::steady_clock;
// Seconds since t0.
inline double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Progress of a long command on stderr: one line rewritten in place on a terminal, plain
// periodic lines otherwise (logs, pipes), nothing with --quiet.
class Progress {
public:
  Progress(bool quiet, double every);
  // One line's numbers: the stage's phase, how far it is (0..1), the wall travel, the speed,
  // the seconds left (NaN: unknown), and one more quantity where extra_name is set.
  struct Line {
    const char* phase;
    double fraction, travel, steps_per_s, eta;
    double extra = NAN;
    const char* extra_name = nullptr;
  };
  void update(const std::string& label, const Line& l);
  void done(); // ends a line rewritten in place
  void note(const std::string& s);

private:
  bool quiet_, tty_;
  double every_;
  Clock::time_point start_ = Clock::now();
  double last_ = -1e9;
  bool dirty_ = false;
};

} // namespace couette::app
