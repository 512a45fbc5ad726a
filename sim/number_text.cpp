#include "sim/number_text.hpp"

#include <charconv>
#include <cstdio>

namespace couette {

std::string number_text(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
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
