// Where `couette` finds its default scene.
#include <string>
#include <system_error>
#include <vector>

#include "app/cli/commands.hpp"

#ifndef COUETTE_SOURCE_DIR
#define COUETTE_SOURCE_DIR "."
#endif

#ifndef COUETTE_INSTALL_DATA_REL
#define COUETTE_INSTALL_DATA_REL "share/couette"
#endif

namespace fs = std::filesystem;

namespace couette::app {

// An installed binary, PREFIX/bin/couette, finds PREFIX/share/couette/assets/ wherever PREFIX
// was moved; the source tree is baked in at build time, so `./build/app/couette` works from
// anywhere.
fs::path find_default_scene() {
  const fs::path rel = fs::path("assets") / "scenes" / "couette_R25.toml";
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  std::vector<fs::path> bases{fs::current_path()};
  if (!ec) bases.push_back(exe.parent_path().parent_path() / COUETTE_INSTALL_DATA_REL);
  bases.push_back(COUETTE_SOURCE_DIR);
  for (const fs::path& base : bases)
    if (fs::exists(base / rel, ec)) return base / rel;
  throw SceneError(
      "cannot find " + rel.string() +
      " under the working directory, beside the installed binary or under " COUETTE_SOURCE_DIR);
}

} // namespace couette::app
