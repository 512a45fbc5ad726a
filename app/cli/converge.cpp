// `couette converge`: the speed-against-error front (app/study/converge/).
#include <memory>

#include "app/cli/commands.hpp"
#include "app/study/converge/converge_command.hpp"

namespace couette::app {

Command add_converge_command(CLI::App& app) {
  auto options = std::make_shared<ConvergeOptions>();
  auto* conv = app.add_subcommand("converge",
                                  "speed against error: every combination of the --vary lists from "
                                  "one start; DIR/converge.{csv,json,png}");
  conv->add_option("scene", options->scene_path, "collision or couette scene file (TOML)")
      ->required();
  conv->add_option("--from", options->from, "couette: the checkpoint every variant starts from");
  conv->add_option("--vary", options->vary,
                   "section.key=a,b,c (repeatable; the cross product runs), e.g. "
                   "run.dt_over_tc=0.01,0.02,0.04")
      ->required();
  conv->add_option("--set", options->sets,
                   "override a scene key for every variant: section.key=value (repeatable)");
  add_out_option(conv, options->out, "output folder (default: the scene's output.dir/converge)");
  conv->add_option("--batches", options->batches,
                   "couette: batches of the measurement for the scatter (default 4)")
      ->transform(whole_number<decltype(options->batches)>());
  conv->add_flag("--quiet", options->quiet, "print nothing but errors");
  return {conv, [options] { return couette_converge(*options); }};
}

} // namespace couette::app
