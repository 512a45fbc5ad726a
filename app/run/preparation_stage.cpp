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

#include "app/run/prepared_cache.hpp"
#include "app/run/stage_driver.hpp"
#include "app/run/steady_start.hpp"
#include "sim/checkpoint.hpp"
#include "sim/run_state.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace couette::app {

namespace {

// A checkpoint, the cache or a fresh preparation; `start` says which.
World start_world(const CouetteOptions& o, const Scene& scene, const fs::path& out, Progress& pr,
                  ShearStart& start) {
  if (!o.from.empty()) {
    Checkpoint ck;
    World w = continue_from_checkpoint(scene, o.from, &ck);
    if (!o.cost_note.empty()) pr.note(o.cost_note);
    start.from = o.from;
    start.travel_before = travel_at_drive(ck, scene);
    return w;
  }
  fs::path cache;
  if (!o.cache_dir.empty()) {
    cache = prepared_cache_path(scene, o.cache_dir);
    std::string why;
    if (auto c = load_prepared(scene, cache, &why)) {
      if (!o.cost_note.empty()) pr.note(o.cost_note + " (less the preparation: it is cached)");
      pr.note("couette: prepared state from the cache " + cache.string());
      start.from = cache.string();
      start.from_cache = true;
      return std::move(*c);
    }
  }
  AnnulusLayout lay;
  World w = build_annulus(scene, &lay);
  if (!o.cost_note.empty()) pr.note(o.cost_note);
  const auto t0 = Clock::now();
  const auto rep = prepare_world(w, scene, pr, out, "", run_context(o, scene));
  finish_preparation(w, scene, out, rep, since(t0), cache, pr, start);
  return w;
}

} // namespace

PrepareReport prepare_world(World& w, const Scene& scene, Progress& pr, const fs::path& out,
                            const std::string& label, StageContext context,
                            const CheckpointState* resumed, const std::string& resumed_from) {
  const Walls walls = w.walls();
  Preparation prep(w, prepare_params(scene));
  StageDriver d(w, scene, out, pr, label);
  if (resumed) {
    w.walls_mut() = walls; // the constructor's start of the approach is not where it stopped
    RunStateIO::restore(prep, resumed->stage_state, resumed_from);
    d.prior_seconds = resumed->wall_seconds;
  }
  set_checkpoint_cadence(d, scene);
  context.stage = "preparation";
  d.context = std::move(context);
  d.stage_state = [&] { return RunStateIO::save(prep); };
  d.meta = CheckpointMeta::of("preparation");
  d.drive(prep, [&](double el, double rate, double f) {
    pr.update(label, {.phase = prep.phase(),
                      .fraction = f,
                      .travel = 0.0,
                      .steps_per_s = rate,
                      .eta = f > 0.05 ? el * (1 - f) / f : NAN,
                      .extra = w.walls().sigma_rr_outer / w.walls().P,
                      .extra_name = "sigma_rr(Ro)/P"});
  });
  pr.done();
  return prep.report();
}

void finish_preparation(World& w, const Scene& scene, const fs::path& out, const PrepareReport& rep,
                        double seconds, const fs::path& cache, Progress& pr, ShearStart& start) {
  start.preparation = PreparationRecord{rep, seconds};
  CheckpointIO::save(w, Checkpoint{scene, CheckpointMeta::of("prepared").text()},
                     (out / "prepared.ckpt").string());
  start.from = (out / "prepared.ckpt").string();
  if (!cache.empty()) {
    try {
      save_prepared(w, scene, cache);
      start.cached_as = cache.string();
    } catch (const std::exception& e) {
      pr.note(std::string("couette: warning: cannot cache the prepared state: ") + e.what());
    }
  }
}

std::optional<World> start_or_report(const CouetteOptions& o, const Scene& scene,
                                     const fs::path& out, Progress& pr, ShearStart& start,
                                     int& code) {
  std::optional<World> w;
  const std::exception_ptr stopped = stopped_by([&] { w = start_world(o, scene, out, pr, start); });
  if (!stopped) return w;
  pr.done();
  code = stopped_preparing(stopped, scene, out);
  return std::nullopt;
}

int stopped_preparing(std::exception_ptr stopped, const Scene& scene, const fs::path& out) {
  StoppedStage st{out, json{{"type", "couette"}, {"scene", scene.source}}, std::nullopt, true,
                  "run"};
  return fail(stopped, &st);
}

} // namespace couette::app
