#pragma once
// Numbers in messages: short enough to read (a bound of 1e308 is "1e+308", not 309 digits) and
// exact enough to tell apart (a value just past a limit never reads as the limit itself).
#include <string>
#include <utility>

namespace couette {

// The shortest text that reads back as v (std::to_chars): 0.1, 1e+06, 25, -inf, nan.
std::string number_text(double v);
// a and b at the fewest significant digits (at least 6) that tell them apart when they differ.
std::pair<std::string, std::string> distinct_texts(double a, double b);

} // namespace couette
