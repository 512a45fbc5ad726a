#include "sim/number_text.hpp"

#include <charconv>
#include <cstdio>
#include <cstdlib>

namespace couette {

std::string number_text(double v) {
  char buf[64];
#if defined(__cpp_lib_to_chars) && __cpp_lib_to_chars >= 201611L
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
#else
  // libc++ 14 (Emscripten's, the browser build) has no floating-point to_chars: the fewest
  // %g digits that read back as v. Only a message's wording can differ from the native build.
  for (int digits = 1; digits < 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) return buf;
  }
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
#endif
}

std::pair<std::string, std::string> distinct_texts(double a, double b) {
  const auto at = [](double v, int digits) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    return std::string(buf);
  };
  for (int digits = 6; digits < 17; ++digits)
    if (a == b || at(a, digits) != at(b, digits)) return {at(a, digits), at(b, digits)};
  return {at(a, 17), at(b, 17)};
}

} // namespace couette
