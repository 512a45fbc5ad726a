#include "sim/threads.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

namespace couette {

int default_threads() {
  if (const char* env = std::getenv("COUETTE_THREADS")) {
    char* end = nullptr;
    const long n = std::strtol(env, &end, 10);
    if (end != env && *end == '\0' && n > 0 && n <= 1024) return static_cast<int>(n);
    // A malformed value falls back to the machine: the variable only ever picks a speed.
  }
  const unsigned hw = std::thread::hardware_concurrency();
  const int cores = hw > 0 ? static_cast<int>(hw) : 1;
  // Cores another process keeps busy are not ours: a thread sharing a core waits at every
  // barrier for its sibling's next time slice (measured on this project's shared 2-core
  // machine at load 27: 600 ms a step on 2 threads against 1.2 ms on 1, N = 1500). The
  // trajectory does not depend on the count, so this choice changes the speed only.
  double load = 0;
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &load) != 1) load = 0;
    std::fclose(f);
  }
  const int busy = load > 0 ? static_cast<int>(load) : 0; // whole cores' worth, rounded down
  return std::max(1, cores - busy);
}

int resolve_threads(int requested) { return requested > 0 ? requested : default_threads(); }

} // namespace couette
