// The `couette` command: the table of its commands (one file each in app/cli/) and the exit
// code of each kind of error.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <vector>

#include "app/cli/commands.hpp"
#include "app/cli/drawing.hpp"
#include "sim/atomic_file.hpp"
#include "sim/checkpoint.hpp"
#include "sim/scene.hpp"

namespace fs = std::filesystem;
namespace app = couette::app;
using couette::SceneError;

namespace {

// The chosen command, or the default one; an error the commands throw becomes its exit code.
int run_chosen(const std::vector<app::Command>& commands, bool top_headless) {
  try {
    for (const app::Command& c : commands)
      if (*c.sub) return c.run();
    return app::default_command(top_headless);
  } catch (const couette::CheckpointError& e) {
    std::fprintf(stderr, "couette: %s\n", e.what());
    return app::kExitBadInput;
  } catch (const couette::OutputError& e) {
    std::fprintf(stderr, "couette: %s\n", e.what());
    return app::kExitBadInput;
  } catch (const fs::filesystem_error& e) {
    std::fprintf(stderr, "couette: %s: %s\n", e.path1().c_str(), e.code().message().c_str());
    return app::kExitBadInput;
  } catch (const SceneError& e) {
    std::fprintf(stderr, "couette: %s\n", e.what());
    return app::kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "couette: error: %s\n", e.what());
    return 1;
  }
}

} // namespace

int main(int argc, char** argv) {
  app::install_drawing();
  CLI::App cli{"couette: 2D DEM of dense granular shear in an annular Couette cell"};
  cli.require_subcommand(0, 1);
  std::string default_scene;
  try {
    default_scene = app::find_default_scene().string();
  } catch (const SceneError&) { default_scene = "assets/scenes/couette_R25.toml, not found here"; }
  cli.footer("With no command: the default scene (" + default_scene +
             ") in a window where a display exists,\n"
             "else offscreen: frames, movie, profiles and summary in out/ (prepared state cached "
             "in out/cache/).");
  std::vector<app::Command> commands;
  commands.push_back(app::add_run_command(cli));
  commands.push_back(app::add_keys_command(cli));
  commands.push_back(app::add_gui_command(cli));
  bool top_headless = false;
  cli.add_flag("--headless", top_headless,
               "with no command: run the default scene offscreen even where a display exists");
  commands.push_back(app::add_prepare_command(cli));
  commands.push_back(app::add_sweep_command(cli));
  commands.push_back(app::add_converge_command(cli));
  commands.push_back(app::add_converge_replot_command(cli));
  commands.push_back(app::add_compare_sectors_command(cli));
  commands.push_back(app::add_campaign_command(cli));
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) { return cli.exit(e) == 0 ? 0 : app::kExitBadInput; }
  return run_chosen(commands, top_headless);
}
