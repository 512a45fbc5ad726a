// The `couette` command: wires scene loading, the simulation core and (later) the renderer.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "app/gui.hpp"
#include "sim/builders.hpp"
#include "sim/scene.hpp"
#include "sim/world.hpp"

namespace fs = std::filesystem;
using couette::Scene;
using couette::SceneError;
using nlohmann::json;

namespace {

constexpr int kExitBadInput = 2;
constexpr int kExitBlowUp = 3;

struct RunOptions {
  std::string scene_path;
  std::vector<std::string> sets;
  std::string out;
  long long steps = -1;
  double time = -1;
  bool quiet = false;
};

Scene load_with_overrides(const RunOptions& o) {
  Scene s = o.scene_path.empty() ? couette::default_scene() : couette::load_scene(o.scene_path);
  for (const auto& a : o.sets) s.set(a);
  if (o.steps >= 0) s.set_value("run.steps", static_cast<long long>(o.steps));
  if (o.time >= 0) s.set_value("run.time", o.time);
  return s;
}

// summary.json is written atomically (temporary file, then rename) so that a reader never sees
// half a file, and it is written on every exit path that has something measured.
void write_json(const fs::path& path, const json& j) {
  fs::create_directories(path.parent_path());
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << j.dump(2) << "\n";
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
}

std::uint64_t steps_for(const Scene& s, const couette::World& w, std::uint64_t fallback) {
  if (s.integer("run.steps") > 0) return static_cast<std::uint64_t>(s.integer("run.steps"));
  if (s.num("run.time") > 0) return static_cast<std::uint64_t>(std::ceil(s.num("run.time") / w.dt()));
  return fallback;
}

json base_summary(const Scene& s, const couette::World& w, double wall_seconds) {
  json j;
  j["scene"] = s.source;
  j["type"] = s.type();
  j["n_grains"] = w.grains().n_free;
  j["n_wall_grains"] = w.grains().size() - w.grains().n_free;
  j["steps"] = w.step_count();
  j["sim_time"] = w.time();
  j["dt"] = w.dt();
  j["dt_over_tc"] = w.dt() / w.smallest_contact_time();
  j["integrator"] = couette::to_string(w.config().integrator);
  j["wall_seconds"] = wall_seconds;
  j["particle_steps_per_second"] =
      wall_seconds > 0 ? static_cast<double>(w.grains().n_free) * w.step_count() / wall_seconds : 0.0;
  j["max_overlap"] = w.max_overlap_seen();
  j["neighbour_rebuilds"] = w.rebuilds();
  j["status"] = "ok";
  return j;
}

int run_command(const RunOptions& o) {
  Scene scene = load_with_overrides(o);
  const fs::path out = o.out.empty() ? fs::path(scene.str("output.dir")) : fs::path(o.out);
  const std::string type = scene.type();
  couette::World world = type == "collision" ? couette::build_collision(scene) : couette::build_box(scene);
  if (type == "couette") {
    std::fprintf(stderr, "couette: %s: scene.type \"couette\" is not available yet\n", scene.source.c_str());
    return kExitBadInput;
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  json extra;
  int code = 0;
  try {
    if (type == "collision") {
      const auto c = couette::collision_spec(scene);
      const std::uint64_t cap = scene.integer("run.steps") > 0 ? static_cast<std::uint64_t>(scene.integer("run.steps")) : 0;
      const auto res = couette::run_collision(world, cap);
      extra["restitution"] = res.restitution;
      extra["contact_duration"] = res.contact_duration;
      extra["contact_duration_over_tc"] = res.contact_duration / world.smallest_contact_time();
      extra["expected_restitution_clipped"] = couette::clipped_restitution(scene.num("material.e"));
      extra["separated"] = res.separated;
      if (c.angle_deg > 0 || c.spin != 0) {
        extra["tangential_restitution"] = res.tangential_restitution;
        extra["rebound_spin"] = res.rebound_spin;
        extra["max_ft_over_mu_fn"] = res.max_ft_over_mu_fn;
      }
    } else {
      const std::uint64_t n = steps_for(scene, world, 1000);
      const double e0 = world.kinetic_energy() + world.elastic_energy();
      world.run(n);
      extra["energy_initial"] = e0;
      extra["energy_final"] = world.kinetic_energy() + world.elastic_energy();
      extra["contacts"] = world.contact_count();
    }
  } catch (const couette::BlowUp& b) {
    std::fprintf(stderr, "couette: %s\n", b.what());
    extra["blow_up"] = {{"step", b.step}, {"grain", b.grain}, {"value", b.value}};
    code = kExitBlowUp;
    json j = base_summary(scene, world, seconds());
    j["status"] = b.what();
    j.update(extra);
    write_json(out / "summary.json", j);
    return code;
  }
  json j = base_summary(scene, world, seconds());
  j.update(extra);
  write_json(out / "summary.json", j);
  if (!o.quiet) std::printf("%s", j.dump(2).append("\n").c_str());
  return code;
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"couette: 2D DEM of dense granular shear in an annular Couette cell"};
  app.require_subcommand(0, 1);
  RunOptions ro;
  auto* run = app.add_subcommand("run", "run a scene and write DIR/summary.json");
  run->add_option("scene", ro.scene_path, "scene file (TOML)")->required();
  run->add_option("--set", ro.sets, "override a scene key: section.key=value (repeatable)");
  run->add_option("--out", ro.out, "output folder (default: the scene's output.dir)");
  auto* steps_opt = run->add_option("--steps", ro.steps, "number of steps");
  run->add_option("--time", ro.time, "simulated time")->excludes(steps_opt);
  run->add_flag("--quiet", ro.quiet, "print nothing but errors");
  auto* keys = app.add_subcommand("keys", "list every scene key with its default and meaning");
  couette::GuiOptions go;
  auto* gui = app.add_subcommand("gui", "show a scene live in a window");
  gui->add_option("scene", go.scene_path, "scene file (TOML)");
  gui->add_option("--set", go.sets, "override a scene key: section.key=value (repeatable)");
  gui->add_option("--screenshot", go.screenshot, "write a PNG of the window after the last frame");
  gui->add_option("--exit-after", go.exit_after, "run this many frames, then exit");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitBadInput;
  }
  try {
    if (*run) return run_command(ro);
    if (*gui) return couette::run_gui(go);
    if (*keys) {
      std::printf("%s", couette::describe_schema().c_str());
      return 0;
    }
    std::printf("%s", app.help().c_str());
    return 0;
  } catch (const SceneError& e) {
    std::fprintf(stderr, "couette: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "couette: error: %s\n", e.what());
    return 1;
  }
}
