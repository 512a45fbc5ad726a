// `couette keys`: every scene key with its default and meaning (sim/scene.hpp).
#include <cstdio>

#include "app/cli/commands.hpp"

namespace couette::app {

Command add_keys_command(CLI::App& app) {
  auto* keys = app.add_subcommand("keys", "list every scene key with its default and meaning");
  return {keys, [] {
            std::printf("%s", describe_schema().c_str());
            return 0;
          }};
}

} // namespace couette::app
