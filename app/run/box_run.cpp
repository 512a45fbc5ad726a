#include "app/run/box_run.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "app/run/box_steps.hpp"
#include "app/run/interrupt.hpp"
#include "app/run/snapshot_fill.hpp"
#include "sim/builders.hpp"
#include "sim/contact_law.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace couette::app {

std::uint64_t steps_for(const Scene& s, const World& w, std::uint64_t fallback) {
  if (s.integer("run.steps") > 0) return static_cast<std::uint64_t>(s.integer("run.steps"));
  if (s.num("run.time") > 0)
    return static_cast<std::uint64_t>(std::ceil(s.num("run.time") / w.dt()));
  return fallback;
}

namespace {

json base_summary(const Scene& s, const World& w, double wall_seconds) {
  json j;
  j["scene"] = s.source;
  j["type"] = s.type();
  j["n_grains"] = w.grains().n_free;
  j["n_wall_grains"] = w.grains().size() - w.grains().n_free;
  j["steps"] = w.step_count();
  j["sim_time"] = w.time();
  j["dt"] = w.dt();
  j["dt_over_tc"] = w.dt() / w.smallest_contact_time();
  j["integrator"] = to_string(w.config().integrator);
  j["wall_seconds"] = wall_seconds;
  j["particle_steps_per_second"] =
      wall_seconds > 0 ? static_cast<double>(w.grains().n_free) * w.step_count() / wall_seconds
                       : 0.0;
  j["max_overlap"] = w.max_overlap_seen();
  j["neighbour_rebuilds"] = w.rebuilds();
  j["status"] = "ok";
  return j;
}

} // namespace

int box_run(const Scene& scene, const fs::path& out, const CouetteOptions& o,
            const BoxFrames& frames) {
  const std::string type = scene.type();
  World world = type == "collision" ? build_collision(scene) : build_box(scene);
  const bool drawing = static_cast<bool>(frames.on_frame);
  const std::uint64_t every = frames.every;
  Snapshot snap;
  auto frame = [&](const World& w, bool end) {
    fill_snapshot(w, snap);
    snap.phase = "running";
    frames.on_frame(snap, end);
  };
  // Steps `n` with a frame every `every` steps (and one of the start).
  auto run_with_frames = [&](World& w, std::uint64_t n) {
    frame(w, n == 0);
    for (std::uint64_t done = 0; done < n;) {
      const std::uint64_t k = std::min(every, n - done);
      w.run(k);
      done += k;
      frame(w, done == n);
    }
  };
  const auto t0 = std::chrono::steady_clock::now();
  auto seconds = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  json extra;
  int code = 0;
  try {
    if (type == "collision") {
      const auto c = collision_spec(scene);
      const std::uint64_t cap = scene.integer("run.steps") > 0
                                    ? static_cast<std::uint64_t>(scene.integer("run.steps"))
                                    : 0;
      // With frames, the collision is replayed: run_collision decides how many steps it takes
      // (until the grains separate), then a copy of the start takes them with frames. The
      // dynamics is deterministic, so the frames show the run that is measured.
      const World start = world;
      const auto res = run_collision(world, cap);
      if (drawing) {
        World replay = start;
        run_with_frames(replay, res.steps);
      }
      extra["restitution"] = res.restitution;
      extra["contact_duration"] = res.contact_duration;
      extra["contact_duration_over_tc"] = res.contact_duration / world.smallest_contact_time();
      extra["expected_restitution_clipped"] = clipped_restitution(scene.num("material.e"));
      extra["separated"] = res.separated;
      if (c.angle_deg > 0 || c.spin != 0) {
        extra["tangential_restitution"] = res.tangential_restitution;
        extra["rebound_spin"] = res.rebound_spin;
        extra["max_ft_over_mu_fn"] = res.max_ft_over_mu_fn;
      }
    } else {
      const std::uint64_t n = steps_for(scene, world, 1000);
      const double e0 = world.kinetic_energy() + world.elastic_energy();
      if (drawing) run_with_frames(world, n);
      else run_box_steps(world, scene, n, out, o.quiet);
      extra["energy_initial"] = e0;
      extra["energy_final"] = world.kinetic_energy() + world.elastic_energy();
      extra["contacts"] = world.contact_count();
    }
  } catch (const Interrupted& e) {
    json j = base_summary(scene, world, seconds());
    j["status"] = "interrupted";
    j["signal"] = e.signal;
    j["checkpoint"] = (out / "checkpoint.ckpt").string();
    write_json(out / "summary.json", j);
    std::fprintf(stderr, "couette: %s at step %llu; state saved in %s\n", e.what(),
                 static_cast<unsigned long long>(world.step_count()),
                 (out / "checkpoint.ckpt").c_str());
    frames.finish();
    return e.exit_code();
  } catch (const BlowUp& b) {
    std::fprintf(stderr, "couette: %s\n", b.what());
    extra["blow_up"] = {{"step", b.step}, {"grain", b.grain}, {"value", b.value}};
    if (fs::exists(out / "last_good.ckpt"))
      extra["blow_up"]["last_good_checkpoint"] = (out / "last_good.ckpt").string();
    code = kExitBlowUp;
    json j = base_summary(scene, world, seconds());
    j["status"] = b.what();
    j.update(extra);
    write_json(out / "summary.json", j);
    frames.finish();
    return code;
  }
  json j = base_summary(scene, world, seconds());
  j.update(extra);
  write_json(out / "summary.json", j);
  frames.finish();
  if (!o.quiet && o.print_summary) std::printf("%s", j.dump(2).append("\n").c_str());
  return code;
}

} // namespace couette::app
