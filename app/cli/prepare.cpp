// `couette prepare`: the cell's preparation alone (app/run/couette_commands.hpp).
#include <memory>

#include "app/cli/commands.hpp"
#include "app/run/interrupt.hpp"

namespace couette::app {

Command add_prepare_command(CLI::App& app) {
  auto po = std::make_shared<CouetteOptions>();
  auto* prep =
      app.add_subcommand("prepare",
                         "couette: deposit and compress frictionless grains to equilibrium at P; "
                         "writes DIR/prepared.ckpt and DIR/summary.json");
  prep->add_option("scene", po->scene_path, "couette scene file (TOML); not with --resume");
  prep->add_option(
      "--resume", po->resume,
      "continue the interrupted preparation in this output folder from its checkpoint.ckpt");
  prep->add_option("--set", po->sets, "override a scene key: section.key=value (repeatable)");
  prep->add_option("--out", po->out, "output folder (default: the scene's output.dir)");
  prep->add_flag("--quiet", po->quiet, "print nothing but errors");
  return {prep, [po] {
            install_interrupt_handlers();
            if (po->resume.empty() && po->scene_path.empty())
              throw SceneError("scene: a scene file is required (or --resume DIR)");
            return po->resume.empty() ? couette_prepare(*po) : resume_command(*po);
          }};
}

} // namespace couette::app
