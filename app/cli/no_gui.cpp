// The window half of app/cli/drawing.hpp where the build has no window (COUETTE_BUILD_GUI=OFF):
// `couette gui` still exists so that it can say so (exit 2).
#include "app/cli/drawing.hpp"

namespace couette::app {

Command add_gui_command(CLI::App& app) {
  auto* gui = app.add_subcommand("gui", "not built here (configure with -DCOUETTE_BUILD_GUI=ON)");
  gui->allow_extras();
  return {gui, []() -> int {
            throw SceneError(
                "gui: this couette is built without the window (configure with "
                "-DCOUETTE_BUILD_GUI=ON)");
          }};
}

std::optional<int> open_default_window(const std::filesystem::path&) { return std::nullopt; }

} // namespace couette::app
