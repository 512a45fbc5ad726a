#include "app/run/cell_stages.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "app/run/cell_outputs.hpp"
#include "sim/checkpoint.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace couette::app {

namespace {

// What "equilibrium" was held to (the scene's prepare.* thresholds) and how it got there (the
// protocol's own settings; the summary's "dt" is the run's again), beside what was reached.
json preparation_settings(const Scene& scene) {
  const PrepareParams pp = prepare_params(scene);
  return {{"equilibrium_criteria",
           {{"kinetic_energy_per_grain_below", pp.ke_per_grain},
            {"wall_speed_below", pp.wall_speed},
            {"stress_and_torque_tol", pp.stress_tol},
            {"held_for", pp.window}}},
          {"preparation_protocol",
           {{"dt_over_tc", pp.dt_over_tc > 0 ? pp.dt_over_tc : pp.run_dt_over_tc},
            {"gp_until_loaded", pp.gp},
            {"approach_damping_time", pp.damping_time}}}};
}

} // namespace

int couette_prepare(const CouetteOptions& o) {
  const Scene scene = load_couette_scene(o);
  const std::string cost = check_couette_cost(o, scene, false);
  const fs::path out = o.out.empty() ? fs::path(scene.str("output.dir")) : fs::path(o.out);
  check_output_folder(out, o.force, "");
  clear_stale_outputs(out, "");
  const OutputFolderGuard guard(out.string());
  Progress pr(o.quiet, scene.num("output.progress_every"));
  AnnulusLayout lay;
  World w = build_annulus(scene, &lay);
  if (!cost.empty()) pr.note(cost);
  return prepare_body(w, scene, o, out, pr, lay, nullptr, "");
}

int prepare_body(World& w, const Scene& scene, const CouetteOptions& o, const fs::path& out,
                 Progress& pr, const std::optional<AnnulusLayout>& layout,
                 const CheckpointState* resumed, const std::string& resumed_from) {
  const auto t0 = Clock::now();
  const std::uint64_t s0 = resumed ? resumed->context.steps0 : w.step_count();
  const double prior = resumed ? resumed->wall_seconds : 0.0;
  StageContext ctx;
  ctx.command = "prepare";
  ctx.scene_source = scene.source;
  ctx.steps0 = s0;
  ctx.layout = layout;
  std::optional<PrepareReport> rep;
  const std::exception_ptr stopped =
      stopped_by([&] { rep = prepare_world(w, scene, pr, out, "", ctx, resumed, resumed_from); });
  pr.done();
  json j = cell_summary(scene, w, prior + since(t0), w.step_count() - s0);
  if (stopped) {
    StoppedStage st{out, std::move(j), w.step_count(), true, "prepare"};
    return fail(stopped, &st);
  }
  j.update(report_json(*rep));
  j.update(preparation_settings(scene));
  j["R_i"] = w.walls().Ri;
  j["sector"] = scene.num("cell.sector");
  if (layout) j.update(layout_json(*layout));
  const fs::path ck = out / "prepared.ckpt";
  CheckpointIO::save(w, Checkpoint{scene, CheckpointMeta::of("prepared").text()}, ck.string());
  j["checkpoint"] = ck.string();
  write_summary(out, j);
  std::error_code ec;
  fs::remove(out / "checkpoint.ckpt", ec); // done: prepared.ckpt holds the end
  if (!o.quiet) std::printf("%s\n", j.dump(2).c_str());
  return kExitOk;
}

} // namespace couette::app
