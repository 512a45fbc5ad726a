#include "app/run/progress.hpp"

#include <cstdio>

#include <unistd.h>

#include "app/run/couette_commands.hpp"

namespace couette::app {

Progress::Progress(bool quiet, double every)
    : quiet_(quiet), tty_(::isatty(2) == 1), every_(every) {}

void Progress::update(const std::string& label, const Line& l) {
  if (quiet_) return;
  const double now = since(start_);
  if (now - last_ < (tty_ ? 0.25 : every_)) return;
  last_ = now;
  char line[256];
  int n = std::snprintf(line, sizeof line, "%s%s%s %5.1f%%  travel %.1f  %.0f steps/s  left %s",
                        label.c_str(), label.empty() ? "" : " ", l.phase, 100 * l.fraction,
                        l.travel, l.steps_per_s, hms(l.eta).c_str());
  if (l.extra_name && std::isfinite(l.extra) && n > 0 && n < static_cast<int>(sizeof line))
    std::snprintf(line + n, sizeof line - n, "  %s %.4g", l.extra_name, l.extra);
  if (tty_) std::fprintf(stderr, "\r%s\033[K", line);
  else std::fprintf(stderr, "%s\n", line);
  std::fflush(stderr);
  dirty_ = tty_;
}
void Progress::done() {
  if (dirty_) std::fprintf(stderr, "\n");
  dirty_ = false;
}
void Progress::note(const std::string& s) {
  if (quiet_) return;
  done();
  std::fprintf(stderr, "%s\n", s.c_str());
}

std::string hms(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  char buf[32];
  const long t = std::lround(s);
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else if (t >= 60) std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

} // namespace couette::app
