// `couette converge-replot`: a converge.png drawn again from its converge.json.
#include <memory>

#include "app/cli/commands.hpp"
#include "app/study/converge/converge_command.hpp"

namespace couette::app {

Command add_converge_replot_command(CLI::App& app) {
  struct Paths {
    std::string json, png;
  };
  auto p = std::make_shared<Paths>();
  auto* replot =
      app.add_subcommand("converge-replot",
                         "draw a converge.png again from its converge.json, the defaults marked "
                         "as they are now");
  replot->add_option("json", p->json, "converge.json of a converge run")->required();
  replot->add_option("--out", p->png, "the picture to write (PNG)")->required();
  return {replot, [p] { return couette_converge_replot(p->json, p->png); }};
}

} // namespace couette::app
