// `couette compare-sectors`: the Appendix A error indicator (app/run/couette_commands.hpp).
#include <memory>

#include "app/cli/commands.hpp"
#include "sim/input_file.hpp"

namespace couette::app {

Command add_compare_sectors_command(CLI::App& app) {
  struct Folders {
    std::string a, b;
  };
  auto f = std::make_shared<Folders>();
  auto* cmp = app.add_subcommand(
      "compare-sectors",
      "couette: Appendix A error indicator epsilon between runs at Theta and 2 Theta");
  cmp->add_option("A", f->a, "run folder (summary.json, profiles.csv)")->required();
  cmp->add_option("B", f->b, "run folder at the other sector")->required();
  return {cmp, [f] {
            for (const std::string& d : {f->a, f->b})
              if (const std::string why = not_a_folder(d, "run folder"); !why.empty())
                throw SceneError(why + " (compare-sectors compares two run folders)");
            return couette_compare_sectors(f->a, f->b);
          }};
}

} // namespace couette::app
