#include "app/run/box_run.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "app/run/stage_state.hpp"
#include "app/run/box_steps.hpp"
#include "app/run/cost_estimate.hpp"
#include "app/run/interrupt.hpp"
#include "app/run/snapshot_fill.hpp"
#include "app/run/summary.hpp"
#include "sim/builders.hpp"
#include "sim/checkpoint.hpp"
#include "sim/contact_law.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace couette::app {

namespace {

// Steps `n` with a snapshot for the outputs every frames.every steps (and one of the start).
// As run_box_steps: a signal between frames saves the state in out/checkpoint.ckpt (the frames
// so far are closed by box_run's failure path).
void run_with_frames(World& w, std::uint64_t n, const BoxFrames& frames, const Scene& scene,
                     const fs::path& out) {
  Snapshot snap;
  auto frame = [&](bool end) {
    fill_snapshot(w, snap);
    snap.phase = "running";
    frames.on_frame(snap, end);
  };
  frame(n == 0);
  for (std::uint64_t done = 0; done < n;) {
    const std::uint64_t k = std::min(frames.every, n - done);
    w.run(k);
    done += k;
    frame(done == n);
    if (interrupt_signal() && done < n) {
      CheckpointIO::save(w, Checkpoint{scene, CheckpointMeta::of("box").text()},
                         (out / "checkpoint.ckpt").string());
      throw Interrupted(interrupt_signal());
    }
  }
}

// A box's cost before its grains are built (issue 20: 10^6 grains for 10^8 steps is refused);
// a collision ends when its two grains separate. The line to print, or empty.
std::string box_cost(const Scene& scene, const CouetteOptions& o) {
  if (scene.type() != "box") return {};
  const double steps = scene.integer("run.steps") > 0 ? double(scene.integer("run.steps"))
                       : scene.num("run.time") > 0
                           ? std::ceil(scene.num("run.time") / estimated_dt(scene))
                           : 1000.0;
  CostEstimate e = estimate_steps(scene, steps);
  e.what = scene.source;
  return check_cost(e, o.force, o.quiet);
}

// Until the grains separate (or run.steps); the summary's measurements.
json collide(World& world, const Scene& scene, const fs::path& out, const BoxFrames& frames) {
  const auto c = collision_spec(scene);
  const std::uint64_t cap =
      scene.integer("run.steps") > 0 ? static_cast<std::uint64_t>(scene.integer("run.steps")) : 0;
  // With frames, the collision is replayed: run_collision decides how many steps it takes
  // (until the grains separate), then a copy of the start takes them with frames. The
  // dynamics is deterministic, so the frames show the run that is measured.
  const World start = world;
  const auto res = run_collision(world, cap);
  if (frames.on_frame) {
    World replay = start;
    run_with_frames(replay, res.steps, frames, scene, out);
  }
  json extra;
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
  return extra;
}

// The box's steps; the summary's energies and contacts.
json step_box(World& world, const Scene& scene, const fs::path& out, bool quiet,
              const BoxFrames& frames) {
  const std::uint64_t n = steps_for(scene, world, 1000);
  const double e0 = world.kinetic_energy() + world.elastic_energy();
  if (frames.on_frame) run_with_frames(world, n, frames, scene, out);
  else run_box_steps(world, scene, n, out, quiet);
  return {{"energy_initial", e0},
          {"energy_final", world.kinetic_energy() + world.elastic_energy()},
          {"contacts", world.contact_count()}};
}

} // namespace

int box_run(const Scene& scene, const fs::path& out, const CouetteOptions& o,
            const BoxFrames& frames) {
  const std::string cost = box_cost(scene, o);
  World world = scene.type() == "collision" ? build_collision(scene) : build_box(scene);
  if (!cost.empty()) std::fprintf(stderr, "%s\n", cost.c_str());
  const auto t0 = std::chrono::steady_clock::now();
  json extra = json::object(); // what the run measured: nothing where it stopped early
  const std::exception_ptr stopped = stopped_by([&] {
    extra = scene.type() == "collision" ? collide(world, scene, out, frames)
                                        : step_box(world, scene, out, o.quiet, frames);
  });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  json j = base_summary(scene, world, seconds, world.step_count());
  j.update(extra);
  if (stopped) {
    StoppedStage st{out, j, world.step_count()};
    const int code = fail(stopped, &st);
    frames.finish();
    return code;
  }
  write_summary(out, j);
  frames.finish();
  if (!o.quiet && o.print_summary) std::printf("%s", j.dump(2).append("\n").c_str());
  return kExitOk;
}

} // namespace couette::app
