// `couette prepare`: the cell's preparation alone (app/run/couette_commands.hpp).
#include <memory>

#include "app/cli/commands.hpp"
#include "app/run/interrupt.hpp"

namespace couette::app {

Command add_prepare_command(CLI::App& app) {
  auto options = std::make_shared<CouetteOptions>();
  auto* prep =
      app.add_subcommand("prepare",
                         "couette: deposit and compress frictionless grains to equilibrium at P; "
                         "writes DIR/prepared.ckpt and DIR/summary.json");
  prep->add_option("scene", options->scene_path, "couette scene file (TOML); not with --resume");
  prep->add_option(
      "--resume", options->resume,
      "continue the interrupted preparation in this output folder from its checkpoint.ckpt");
  prep->add_option("--set", options->sets, "override a scene key: section.key=value (repeatable)");
  add_out_option(prep, options->out, "output folder (default: the scene's output.dir)");
  add_force_flag(prep, options->force);
  prep->add_flag("--quiet", options->quiet, "print nothing but errors");
  return {prep, [options] {
            install_interrupt_handlers();
            if (options->resume.empty() && options->scene_path.empty())
              throw SceneError("scene: a scene file is required (or --resume DIR)");
            options->resume_as = "prepare"; // a run's folder is not continued as a preparation
            return options->resume.empty() ? couette_prepare(*options) : resume_command(*options);
          }};
}

} // namespace couette::app
