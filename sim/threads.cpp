#include "sim/threads.hpp"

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
  return hw > 0 ? static_cast<int>(hw) : 1;
}

int resolve_threads(int requested) { return requested > 0 ? requested : default_threads(); }

} // namespace couette
