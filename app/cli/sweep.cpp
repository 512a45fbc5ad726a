// `couette sweep`: steady states for decreasing V_theta (app/run/couette_commands.hpp).
#include <cstdlib>
#include <memory>
#include <sstream>

#include "app/cli/commands.hpp"
#include "app/run/interrupt.hpp"

namespace couette::app {

namespace {

struct SweepArgs {
  CouetteOptions options;
  std::string v_list; // --V as given: comma-separated numbers
};

int sweep_command(SweepArgs& a) {
  std::stringstream ss(a.v_list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size())
      throw SceneError("--V: not a number: '" + item + "'");
    a.options.V.push_back(v);
  }
  return couette_sweep(a.options);
}

} // namespace

Command add_sweep_command(CLI::App& app) {
  auto a = std::make_shared<SweepArgs>();
  CouetteOptions& so = a->options;
  auto* sweep = app.add_subcommand("sweep",
                                   "couette: steady states for decreasing V_theta, each from the "
                                   "previous one; DIR/V_<v>/ per value and DIR/sweep.csv");
  sweep->add_option("scene", so.scene_path, "couette scene file (TOML)")->required();
  sweep
      ->add_option("--V", a->v_list,
                   "comma-separated V_theta values, e.g. 2.5,1.0,0.25 (run from the highest down)")
      ->required();
  sweep->add_option("--set", so.sets, "override a scene key: section.key=value (repeatable)");
  sweep->add_option("--out", so.out, "output folder (default: the scene's output.dir)");
  sweep->add_option("--from", so.from, "start from this checkpoint (default: prepare first)");
  sweep->add_flag("--quiet", so.quiet, "print nothing but errors");
  return {sweep, [a] {
            install_interrupt_handlers();
            return sweep_command(*a);
          }};
}

} // namespace couette::app
