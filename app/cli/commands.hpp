#pragma once
// The commands of `couette`, one file each in app/cli/; main.cpp is their table. Each adds its
// subcommand and options to the command line and says what runs when it is the one chosen.
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>

#include <CLI/CLI.hpp>

#include "app/run/couette_commands.hpp"

namespace couette::app {

// A whole number in decimal that fits T, as typed. CLI11 alone reads 010 as octal 8 and 0x10 as
// 16, and turns 99999999999999999999 into INT64_MAX, which a later check then quotes back as
// the value given (issue 20). Leading zeros are dropped, so 010 is ten: a transform(), since
// check() discards what a validator changes.
template <class T> CLI::Validator whole_number() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        const std::size_t sign = !v.empty() && (v[0] == '+' || v[0] == '-') ? 1 : 0;
        if (v.size() == sign || v.find_first_not_of("0123456789", sign) != std::string::npos)
          return "expected a whole number (got '" + v + "')";
        errno = 0;
        const long long n = std::strtoll(v.c_str(), nullptr, 10);
        if (errno == ERANGE || n < std::numeric_limits<T>::min() ||
            n > std::numeric_limits<T>::max())
          return v + " overflows (at most " + std::to_string(std::numeric_limits<T>::max()) + ")";
        v = std::to_string(n);
        return {};
      },
      "");
}

// A finite number as typed: CLI11 reads 1e999 as inf and nan as NaN, which a later check would
// quote back as "inf" or let through.
inline CLI::Validator finite_number() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        char* end = nullptr;
        errno = 0;
        const double x = std::strtod(v.c_str(), &end);
        if (v.empty() || !end || *end != 0) return "expected a number (got '" + v + "')";
        if (errno == ERANGE && std::isinf(x)) return v + " overflows (a finite number is expected)";
        if (!std::isfinite(x)) return "must be a finite number (got '" + v + "')";
        return {};
      },
      "");
}

// A whole number >= 1 (--vtk, --jobs, --frames), refused with the value as typed: CLI11's own
// range check would print its bound, 1.79769e+308, in 309 digits.
inline CLI::Validator positive_count(const char* what) {
  return CLI::Validator(
      [what](std::string& v) {
        char* end = nullptr;
        errno = 0;
        const long long n = std::strtoll(v.c_str(), &end, 10);
        const bool whole = !v.empty() && end && *end == 0 && errno == 0;
        return whole && n > 0
                   ? std::string()
                   : "must be a positive number of " + std::string(what) + " (got " + v + ")";
      },
      "N");
}

struct Command {
  CLI::App* sub = nullptr;  // the subcommand, its options bound
  std::function<int()> run; // after parsing, if chosen: the exit code (throws on bad input)
};

Command add_run_command(CLI::App& app);
Command add_keys_command(CLI::App& app);
Command add_gui_command(CLI::App& app); // gui.cpp, or built without the window no_gui.cpp
Command add_prepare_command(CLI::App& app);
Command add_sweep_command(CLI::App& app);
Command add_converge_command(CLI::App& app);
Command add_converge_replot_command(CLI::App& app);
Command add_compare_sectors_command(CLI::App& app);
Command add_campaign_command(CLI::App& app);

// `couette run`: the options shared with the annular-cell commands, plus frames and movie.
struct RunOptions : CouetteOptions {
  std::string cache; // couette: prepared-state cache folder (CLI11 binds a string)
  // frames and movie
  long long frames = 0; // draw every this many steps (PNG frames unless only --movie)
  std::string movie;
  std::string colouring = "velocity";
  std::string size = "1280x720";
  bool plots = false;
  bool inner_wall = false;
  long long vtk = 0; // ParaView files every this many steps (app/run/vtk_output.hpp)
};

// A run of any scene type (run.cpp): the cell's couette_run or box_run, with frames and VTK.
int run_command(const RunOptions& o);
// --resume DIR of `run` and `prepare` (resume.cpp): everything the run needs is in DIR's
// checkpoint; options that would change it are refused rather than ignored.
int resume_command(const CouetteOptions& o);
int resume_command(const RunOptions& o);

// --force (options.cpp): replace what the output folder holds, or start an absurdly costly run.
void add_force_flag(CLI::App* sub, bool& force);
// --out DIR, refused when given empty (it would mean the default folder, silently).
CLI::Option* add_out_option(CLI::App* sub, std::string& out, const std::string& doc);

// The default scene (default_scene.cpp): under the working directory first (a checkout), then
// beside an installed binary, then under the source tree this binary was built from.
std::filesystem::path find_default_scene();

} // namespace couette::app
