// Options several commands share: --force, and the checks that keep an option from being
// silently ignored (issue 20: `--out ""` wrote into the scene's default folder).
#include "app/cli/commands.hpp"

namespace couette::app {

void add_force_flag(CLI::App* sub, bool& force) {
  sub->add_flag("--force", force,
                "start although the output folder holds another run (or an interrupted one) "
                "whose results this replaces, or although the cost estimate is absurd");
}

CLI::Option* add_out_option(CLI::App* sub, std::string& out, const std::string& doc) {
  return sub->add_option("--out", out, doc)
      ->check(CLI::Validator(
          [](std::string& v) {
            return v.empty() ? std::string("an empty folder name (leave --out out for the default)")
                             : std::string();
          },
          "DIR"));
}

} // namespace couette::app
