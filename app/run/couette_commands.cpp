#include "app/run/couette_commands.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>
#include <string_view>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "app/run/cost_estimate.hpp"
#include "app/run/interrupt.hpp"
#include "app/run/prepared_cache.hpp"
#include "app/run/snapshot_fill.hpp"
#include "app/run/steady_start.hpp"
#include "sim/layer_map.hpp"
#include "sim/annulus.hpp"
#include "sim/atomic_file.hpp"
#include "sim/builders.hpp"
#include "sim/checkpoint.hpp"
#include "sim/profiles.hpp"
#include "sim/protocol.hpp"
#include "sim/run_state.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace couette::app {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Progress of a long command on stderr: one line rewritten in place on a terminal, plain
// periodic lines otherwise (logs, pipes), nothing with --quiet.
class Progress {
public:
  Progress(bool quiet, double every) : quiet_(quiet), tty_(::isatty(2) == 1), every_(every) {}
  // One line's numbers: the stage's phase, how far it is (0..1), the wall travel, the speed,
  // the seconds left (NaN: unknown), and one more quantity where extra_name is set.
  struct Line {
    const char* phase;
    double fraction, travel, steps_per_s, eta;
    double extra = NAN;
    const char* extra_name = nullptr;
  };
  void update(const std::string& label, const Line& l) {
    if (quiet_) return;
    const double now = since(start_);
    if (now - last_ < (tty_ ? 0.25 : every_)) return;
    last_ = now;
    char line[256];
    int n = std::snprintf(line, sizeof line, "%s%s%s %5.1f%%  travel %.1f  %.0f steps/s  left %s",
                          label.c_str(), label.empty() ? "" : " ", l.phase, 100 * l.fraction,
                          l.travel, l.steps_per_s, hms(l.eta).c_str());
    if (l.extra_name && std::isfinite(l.extra) && n > 0 && n < static_cast<int>(sizeof line))
      std::snprintf(line + n, sizeof line - n, "  %s %.4g", l.extra_name, l.extra);
    if (tty_) std::fprintf(stderr, "\r%s\033[K", line);
    else std::fprintf(stderr, "%s\n", line);
    std::fflush(stderr);
    dirty_ = tty_;
  }
  void done() {
    if (dirty_) std::fprintf(stderr, "\n");
    dirty_ = false;
  }
  void note(const std::string& s) {
    if (quiet_) return;
    done();
    std::fprintf(stderr, "%s\n", s.c_str());
  }

private:
  bool quiet_, tty_;
  double every_;
  Clock::time_point start_ = Clock::now();
  double last_ = -1e9;
  bool dirty_ = false;
};

// base_summary and what the cell adds: its whole step count, threads, friction and outer radius.
json cell_summary(const Scene& s, const World& w, double wall_seconds, std::uint64_t steps) {
  json j = base_summary(s, w, wall_seconds, steps);
  j["total_steps"] = w.step_count();
  j["threads"] = w.threads();
  j["mu"] = w.config().material.mu;
  j["Ro"] = w.walls().Ro;
  return j;
}

// Steps a stage (a Preparation or a ShearRun) to its end in chunks, with what a long stage
// needs around it: progress, periodic checkpoints, frames, a copy of the last good state in
// memory for a blow-up, a stop at a signal.
struct StageDriver {
  StageDriver(World& w_, const Scene& s_, fs::path out_, Progress& p_, std::string label_)
      : w(w_), scene(s_), out(std::move(out_)), progress(p_), label(std::move(label_)) {}
  World& w;
  const Scene& scene;
  fs::path out;
  Progress& progress;
  std::string label;
  std::string last_good; // serialized state of the last chunk that completed
  // Periodic checkpoints (out/checkpoint.ckpt, what --resume continues from): every
  // checkpoint_every steps and every checkpoint_seconds of wall-clock time, at chunk ends.
  std::uint64_t checkpoint_every = 0, last_checkpoint = 0;
  double checkpoint_seconds = 0;
  Clock::time_point last_checkpoint_time = Clock::now();
  std::string meta;
  // The protocol state a periodic checkpoint carries: `context` (command, options, what came
  // before this stage), the stage's own state, and the wall-clock seconds spent so far.
  nlohmann::json context;
  std::function<nlohmann::json()> stage_state;
  double prior_seconds = 0; // spent before a --resume
  Clock::time_point t_start = Clock::now();

  void save_periodic() {
    Checkpoint ck = info();
    if (stage_state) {
      json st = context;
      st["stage_state"] = stage_state();
      st["wall_seconds"] = prior_seconds + since(t_start);
      ck.state = encode_run_state(st);
    }
    CheckpointIO::save(w, ck, (out / "checkpoint.ckpt").string());
    last_checkpoint = w.step_count();
    last_checkpoint_time = Clock::now();
  }
  std::function<std::string()> meta_now; // when set, the metadata at the time of saving
  // Frames: frame() at the start and after every frame_every steps of the stage (chunks end
  // there, so frames are evenly spaced in steps whatever the chunk size).
  std::uint64_t frame_every = 0;
  std::function<void()> frame;
  std::uint64_t chunk = 200; // steps between progress checks (and the status callback's samples)

  Checkpoint info() const { return Checkpoint{scene, meta_now ? meta_now() : meta}; }

  template <class Stage, class Status> void drive(Stage& st, Status status) {
    const auto t0 = Clock::now();
    const std::uint64_t s0 = w.step_count();
    last_checkpoint = s0;
    last_good = CheckpointIO::serialize(w, info());
    std::uint64_t good_step = s0;
    std::uint64_t next_frame = frame_every;
    if (frame_every && frame) frame();
    try {
      loop(st, status, t0, s0, good_step, next_frame);
    } catch (const BlowUp&) {
      // The contract: the last good state is saved, whatever stage blew up.
      write_file_atomic((out / "last_good.ckpt").string(), last_good);
      throw;
    }
  }

  template <class Stage, class Status>
  void loop(Stage& st, Status& status, Clock::time_point t0, std::uint64_t s0,
            std::uint64_t& good_step, std::uint64_t& next_frame) {
    while (!st.done()) {
      std::uint64_t n = chunk;
      if (frame_every && frame) n = std::min(n, next_frame - (w.step_count() - s0));
      st.advance(n);
      if (frame_every && frame && w.step_count() - s0 >= next_frame) {
        frame();
        next_frame += frame_every;
      }
      // Every 5000 steps a copy of the state stays in memory for a blow-up report.
      if (w.step_count() - good_step >= 5000) {
        last_good = CheckpointIO::serialize(w, info());
        good_step = w.step_count();
      }
      const double el = since(t0);
      const double rate = el > 0 ? (w.step_count() - s0) / el : 0;
      const double f = st.fraction();
      status(el, rate, f);
      if ((checkpoint_every && w.step_count() - last_checkpoint >= checkpoint_every) ||
          (checkpoint_seconds > 0 && since(last_checkpoint_time) >= checkpoint_seconds))
        save_periodic();
      if (interrupt_signal()) {
        // A whole chunk of steps is done: the state is a consistent one to continue from.
        save_periodic();
        throw Interrupted(interrupt_signal());
      }
    }
  }
};

void set_checkpoint_cadence(StageDriver& d, const Scene& scene) {
  d.checkpoint_every = static_cast<std::uint64_t>(scene.integer("output.checkpoint_every"));
  d.checkpoint_seconds = scene.num("output.checkpoint_seconds");
}

// Preparation with progress; returns its report. Throws what the world throws. `context`: what
// a periodic checkpoint needs to resume the command; `resumed`: the state of such a checkpoint.
PrepareReport prepare_world(World& w, const Scene& scene, Progress& pr, const fs::path& out,
                            const std::string& label, json context, const json* resumed = nullptr,
                            const std::string& resumed_from = "") {
  const Walls walls = w.walls();
  Preparation prep(w, prepare_params(scene));
  StageDriver d(w, scene, out, pr, label);
  if (resumed) {
    w.walls_mut() = walls; // the constructor's start of the approach is not where it stopped
    RunStateIO::restore(prep, resumed->at("stage_state"), resumed_from);
    d.prior_seconds = resumed->value("wall_seconds", 0.0);
  }
  set_checkpoint_cadence(d, scene);
  context["stage"] = "preparation";
  d.context = std::move(context);
  d.stage_state = [&] { return RunStateIO::save(prep); };
  d.meta = R"({"stage":"preparation"})";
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

void apply_drive(World& w, const Scene& s) {
  Walls& wl = w.walls_mut();
  wl.P = s.num("drive.P");
  wl.gp = s.num("drive.gp");
}

bool all_finite(const SnapshotProfiles& p) {
  for (const auto& c : p.columns)
    for (double v : c)
      if (!std::isfinite(v)) return false;
  return true;
}

std::uint64_t fixed_steps(const CouetteOptions& o, const Scene& s, const World& w) {
  return o.until_steady ? 0 : steps_for(s, w, 0); // 0: the steady-state protocol
}

struct ShearOutcome {
  int code = kExitOk;
  json summary;
};

// The energy ledger of a shear run (run.energy_ledger): restarted at its start, a row of
// DIR/energy.csv after every chunk of steps, the totals in summary.json.
class EnergySeries {
public:
  EnergySeries(World& w, bool on, double V) : w_(w), on_(on), V_(V), t0_(w.time()) {
    if (on_) w_.set_energy_ledger(true);
  }
  void row() {
    if (!on_) return;
    const EnergyLedger& l = w_.ledger();
    char b[256];
    std::snprintf(b, sizeof b, "%.8g,%.6g,%.10g,%.10g,%.10g,%.10g,%.10g,%.6g\n", w_.time() - t0_,
                  std::fabs(V_) * (w_.time() - t0_), l.work_in(), l.dissipated_normal,
                  l.dissipated_friction, l.stored_change(), l.residual(),
                  l.work_in() != 0 ? l.residual() / l.work_in() : 0.0);
    csv_ += b;
  }
  // What --resume needs to continue the series: its rows so far, its origin in time and the
  // ledger's sums (the resumed run's energy.csv and totals are then a whole run's, bit for bit).
  json save() const {
    if (!on_) return nullptr;
    return {{"t0", t0_}, {"csv", csv_}, {"ledger", RunStateIO::save(w_.ledger())}};
  }
  void restore(const json& j, const std::string& name) {
    if (!on_ || j.is_null()) return; // a checkpoint of a run without the ledger, or before it
    try {
      t0_ = j.at("t0").get<double>();
      csv_ = j.at("csv").get<std::string>();
      w_.restore_energy_ledger(RunStateIO::energy_ledger(j.at("ledger"), name));
    } catch (const json::exception&) {
      throw CheckpointError(name + ": checkpoint's energy series is corrupt");
    }
  }
  void finish(const fs::path& out, json& j) {
    if (!on_) return;
    row();
    write_file_atomic((out / "energy.csv").string(),
                      "time,wall_travel,work_in,dissipated_normal,dissipated_friction,stored_"
                      "change,residual,residual_over_work_in\n" +
                          csv_);
    const EnergyLedger& l = w_.ledger();
    j["energy_ledger"] = {
        {"work_in", l.work_in()},
        {"work_inner_wall", l.work_inner},
        {"work_outer_wall", l.work_outer},
        {"pressure_work", l.pressure_work},
        {"dissipated_normal", l.dissipated_normal},
        {"dissipated_friction", l.dissipated_friction},
        {"stored_change", l.stored_change()},
        {"residual", l.residual()},
        {"residual_over_work_in", l.work_in() != 0 ? l.residual() / l.work_in() : 0.0},
        {"series", (out / "energy.csv").string()}};
  }

private:
  World& w_;
  bool on_;
  double V_, t0_;
  std::string csv_;
};

json slip_json(const WallSlip& s) {
  if (s.samples() == 0) return json{{"first_layer", nullptr}};
  return json{
      {"first_layer",
       {{"v_theta_over_V_theta", s.v_ratio()},
        {"spin", s.spin()},
        {"wall_spin", s.wall_spin()},
        {"spin_over_wall_spin", s.wall_spin() != 0 ? s.spin() / s.wall_spin() : 0.0},
        {"samples", s.samples()},
        {"definition",
         "grains with r - Ri in [0.5, 1.5) d (layer 1), running means over the measurement"}}}};
}

LayerMapPainter& layer_map_painter() {
  static LayerMapPainter painter;
  return painter;
}

// layer_map.csv, and layer_map.png where the build draws pictures, in `out`; the summary's note
// of them.
json write_layer_map(const LayerMap& m, const fs::path& out) {
  write_file_atomic((out / "layer_map.csv").string(), m.to_csv());
  json png = nullptr; // a core-only build (COUETTE_BUILD_RENDER=OFF) draws no pictures
  if (layer_map_painter()) {
    layer_map_painter()(m.snapshot(), out / "layer_map.png");
    png = (out / "layer_map.png").string();
  }
  return json{
      {"layer_map",
       {{"csv", (out / "layer_map.csv").string()}, {"png", png}, {"samples", m.samples()}}}};
}

// What a shear run steps and measures: the ShearRun (torque, profiles), the first layer's
// running means, the energy series and the layer map; a periodic checkpoint's stage state holds
// them all. `resumed`, `resumed_from`: as for prepare_world.
struct ShearStage {
  ShearStage(World& w, const Scene& scene, const CouetteOptions& o, const json& pre,
             const json* resumed, const std::string& resumed_from)
      : run(w, params(w, scene, o, pre, resumed, resumed_from),
            resumed ? RunStateIO::profile_options(
                          resumed->at("stage_state").at("profiles").at("options"), resumed_from)
                    : profile_options(scene)),
        energy(w, scene.flag("run.energy_ledger"), run.params().V_theta) {
    if (o.layer_map) layers.emplace(w);
    if (resumed) restore(resumed->at("stage_state"), resumed_from);
  }
  ShearRun run;
  WallSlip slip; // the first layer's running means, sampled once a chunk of the measurement
  EnergySeries energy;
  std::optional<LayerMap> layers;

  json save() const {
    json st = RunStateIO::save(run);
    st["first_layer"] = RunStateIO::save(slip);
    st["energy"] = energy.save();
    if (layers) st["layer_map"] = RunStateIO::save(*layers);
    return st;
  }
  // Once a chunk (200 steps, or 20 with the layer map; a small fraction of a diameter of travel
  // at V = 1): the slip and the layer map average over the measurement, as the profiles do.
  void sample(World& w) {
    if (std::string_view(run.phase()) != "transient") {
      slip.sample(w);
      if (layers) layers->sample(w);
    }
    energy.row();
  }
  // The summary's measurements, the output files written into `out`; `finite` false where the
  // profiles hold a non-finite value.
  json outputs(const World& w, const fs::path& out, bool& finite) {
    json j;
    energy.finish(out, j);
    finite = true;
    if (run.profiles().samples() > 0) {
      j.update(write_shear_outputs(out.string(), run, w));
      const auto r = run.result();
      finite = all_finite(r.smooth) && all_finite(r.fine);
    } else {
      j["samples"] = 0;
      j["S"] = run.S_now() / stress_unit(w.walls().P);
      j["S_sim_units"] = run.S_now();
      j["steady"] = false;
      j["wall_travel_since_change"] = run.travel_since_change();
    }
    j.update(slip_json(slip));
    if (layers) j.update(write_layer_map(*layers, out));
    j["phase"] = run.phase();
    return j;
  }

private:
  static ShearParams params(const World& w, const Scene& scene, const CouetteOptions& o,
                            const json& pre, const json* resumed, const std::string& from) {
    if (resumed) return RunStateIO::shear_params(resumed->at("stage_state").at("params"), from);
    ShearParams sp = shear_params(scene, o.until_steady, fixed_steps(o, scene, w));
    // A continued steady state has already travelled at this drive (app/run/steady_start.hpp);
    // a resumed run carries it in its protocol state.
    sp.travel_before = pre.value("travel_before", 0.0);
    return sp;
  }
  void restore(const json& st, const std::string& from) {
    RunStateIO::restore(run, st, from);
    // Each absent in checkpoints written before it was saved.
    if (const auto it = st.find("first_layer"); it != st.end())
      RunStateIO::restore(slip, *it, from);
    if (const auto it = st.find("energy"); it != st.end()) energy.restore(*it, from);
    if (const auto it = st.find("layer_map"); layers && it != st.end())
      RunStateIO::restore(*layers, *it, from);
  }
};

// The driver's frames of a shear: the snapshot of the cell and its profiles so far, with the
// speed since the shear started.
void shear_frames(StageDriver& d, const CouetteOptions& o, const ShearRun& run, std::uint64_t s0,
                  std::function<double()> seconds) {
  if (!o.on_frame || !o.frame_every) return;
  d.frame_every = o.frame_every;
  d.frame = [&o, &run, &w = d.w, s0, seconds, snap = std::make_shared<Snapshot>()] {
    fill_shear_snapshot(w, run, *snap);
    const double el = seconds();
    snap->steps_per_second = el > 0 ? double(w.step_count() - s0) / el : 0;
    snap->particle_steps_per_second = snap->steps_per_second * double(w.grains().n_free);
    o.on_frame(*snap);
  };
}

// One shear run at the scene's V_theta from the world's state, writing everything into `out`.
// `context` and `resumed` as for prepare_world.
ShearOutcome shear(World& w, const Scene& scene, const CouetteOptions& o, const fs::path& out,
                   Progress& pr, const std::string& label, const json& pre, json context = {},
                   const json* resumed = nullptr, const std::string& resumed_from = "") {
  create_output_folder(out.string()); // not again if it vanished since the preparation
  apply_drive(w, scene);
  const auto t0 = Clock::now();
  const std::uint64_t s0 = resumed ? resumed->at("steps0").get<std::uint64_t>() : w.step_count();
  const double prior_seconds = resumed ? resumed->value("wall_seconds", 0.0) : 0.0;
  ShearStage stage(w, scene, o, pre, resumed, resumed_from);
  const std::function<double()> seconds = [&] { return prior_seconds + since(t0); };
  StageDriver d(w, scene, out, pr, label);
  set_checkpoint_cadence(d, scene);
  d.prior_seconds = prior_seconds;
  // A sweep's runs have no context: their checkpoints are not ones to resume.
  const bool resumable = !context.is_null();
  if (resumable) {
    context["stage"] = "shear";
    context["steps0"] = s0;
    context["pre"] = pre;
    d.context = std::move(context);
    d.stage_state = [&] { return stage.save(); };
  }
  std::ostringstream meta;
  meta << R"({"stage":"shear","V_theta":)" << scene.num("drive.V_theta") << "}";
  d.meta = meta.str();
  d.meta_now = [&] {
    return shear_meta(scene.num("drive.V_theta"), scene.num("drive.P"),
                      stage.run.travel_since_change());
  };
  if (stage.layers) d.chunk = 20; // the map's samples: 0.1 % of the stepping's cost each, 20x more
  shear_frames(d, o, stage.run, s0, seconds);
  const std::exception_ptr stopped = stopped_by([&] {
    d.drive(stage.run, [&](double el, double rate, double f) {
      stage.sample(w);
      pr.update(label, {.phase = stage.run.phase(),
                        .fraction = f,
                        .travel = stage.run.wall_travel(),
                        .steps_per_s = rate,
                        .eta = f > 0 ? el * (1 - f) / f : NAN,
                        .extra = stage.run.S_mean() / stress_unit(w.walls().P),
                        .extra_name = "S/P"});
    });
  });
  pr.done();
  if (!stopped) CheckpointIO::save(w, d.info(), (out / "final.ckpt").string());
  ShearOutcome res;
  res.summary = cell_summary(scene, w, seconds(), w.step_count() - s0);
  res.summary.update(pre);
  bool finite = true;
  res.summary.update(stage.outputs(w, out, finite));
  if (!finite) {
    res.summary["status"] = "non-finite value in the profiles";
    res.code = kExitBlowUp;
  }
  if (stopped) {
    StoppedStage st{out, std::move(res.summary), w.step_count(), false,
                    resumable ? "run" : nullptr};
    res.code = fail(stopped, &st);
    res.summary = std::move(st.summary);
    return res;
  }
  res.summary["checkpoint"] = (out / "final.ckpt").string();
  write_summary(out, res.summary);
  // The run is complete: final.ckpt holds its end, and a resume has nothing left to continue.
  std::error_code ec;
  fs::remove(out / "checkpoint.ckpt", ec);
  return res;
}

// What a periodic checkpoint of `run` needs besides the stage's state to resume the command.
json run_context(const CouetteOptions& o, const Scene& scene) {
  return {{"command", "run"},
          {"scene_source", scene.source},
          {"until_steady", o.until_steady},
          {"layer_map", o.layer_map},
          {"cache", o.cache_dir.string()}};
}

void finish_preparation(World& w, const Scene& scene, const fs::path& out, const PrepareReport& rep,
                        double seconds, const fs::path& cache, Progress& pr, json& pre);

// The world a run or sweep starts from: a checkpoint, or a fresh preparation (saved in out).
World start_world(const CouetteOptions& o, const Scene& scene, const fs::path& out, Progress& pr,
                  json& pre) {
  if (!o.from.empty()) {
    Checkpoint ck;
    World w = continue_from_checkpoint(scene, o.from, &ck);
    if (!o.cost_note.empty()) pr.note(o.cost_note);
    pre["from"] = o.from;
    pre["travel_before"] = travel_at_drive(ck, scene);
    return w;
  }
  fs::path cache;
  if (!o.cache_dir.empty()) {
    cache = prepared_cache_path(scene, o.cache_dir);
    std::string why;
    if (auto c = load_prepared(scene, cache, &why)) {
      if (!o.cost_note.empty()) pr.note(o.cost_note + " (less the preparation: it is cached)");
      pr.note("couette: prepared state from the cache " + cache.string());
      pre["from"] = cache.string();
      pre["from_cache"] = true;
      return std::move(*c);
    }
  }
  AnnulusLayout lay;
  World w = build_annulus(scene, &lay);
  if (!o.cost_note.empty()) pr.note(o.cost_note);
  const auto t0 = Clock::now();
  const auto rep = prepare_world(w, scene, pr, out, "", run_context(o, scene));
  finish_preparation(w, scene, out, rep, since(t0), cache, pr, pre);
  return w;
}

void finish_preparation(World& w, const Scene& scene, const fs::path& out, const PrepareReport& rep,
                        double seconds, const fs::path& cache, Progress& pr, json& pre) {
  pre["preparation"] = rep.to_json();
  pre["preparation"]["wall_seconds"] = seconds;
  CheckpointIO::save(w, Checkpoint{scene, R"({"stage":"prepared"})"},
                     (out / "prepared.ckpt").string());
  pre["from"] = (out / "prepared.ckpt").string();
  if (!cache.empty()) {
    try {
      save_prepared(w, scene, cache);
      pre["cached_as"] = cache.string();
    } catch (const std::exception& e) {
      pr.note(std::string("couette: warning: cannot cache the prepared state: ") + e.what());
    }
  }
}

std::string fmt_V(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

} // namespace

std::string hms(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  char buf[32];
  const long t = std::lround(s);
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else if (t >= 60) std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

void clear_stale_outputs(const fs::path& out, const std::string& keep) {
  std::error_code ec;
  const fs::path kept = keep.empty() ? fs::path() : fs::weakly_canonical(keep, ec);
  for (const char* f :
       {"summary.json", "final.ckpt", "checkpoint.ckpt", "last_good.ckpt", "prepared.ckpt",
        "profiles.csv", "profiles_fine.csv", "law.csv", "reference.csv", "sweep.csv", "energy.csv",
        "layer_map.csv", "layer_map.png", "couette.pvd", "profiles.vtp", "movie.mp4"}) {
    const fs::path p = out / f;
    if (!kept.empty() && fs::weakly_canonical(p, ec) == kept) continue;
    fs::remove(p, ec);
  }
}

void check_output_folder(const fs::path& out, bool force, const std::string& from) {
  std::error_code ec;
  if (force || !fs::is_directory(out, ec)) return;
  if (!from.empty() &&
      fs::weakly_canonical(fs::path(from).parent_path(), ec) == fs::weakly_canonical(out, ec))
    return;
  if (fs::exists(out / "checkpoint.ckpt", ec))
    throw SceneError(out.string() +
                     ": holds an interrupted run (checkpoint.ckpt; continue it with --resume " +
                     out.string() + "); --force replaces it, or choose another --out");
  std::string held;
  // A run killed before it wrote a summary or a periodic checkpoint left nothing to keep: the
  // same command again starts it over (tests/test_faults.cpp, kill -9).
  for (const char* f : {"summary.json", "final.ckpt"})
    if (fs::exists(out / f, ec)) held += std::string(held.empty() ? "" : ", ") + f;
  if (!held.empty())
    throw SceneError(out.string() + ": holds the results of another run (" + held +
                     "); --force replaces them, or choose another --out");
}

static void check_compatible(const Scene& scene, const Checkpoint& ck, const std::string& path) {
  // The geometry and the material live in the checkpoint's state; a scene asking for others
  // cannot be honoured by continuing from it. The integrator, the time step and the skin can:
  // continue_from_checkpoint switches them (CheckpointIO::change_stepping).
  for (const char* k :
       {"cell.n", "cell.Ri", "cell.sector", "grains.d_min", "grains.d_max", "material.kappa",
        "material.e", "material.kt_over_kn", "run.max_overlap", "run.sort_every"}) {
    if (scene.values.at(k) != ck.scene.values.at(k)) {
      std::ostringstream os;
      os << scene.source << ": " << k << " differs from the checkpoint " << path
         << "'s value; a run from a checkpoint keeps its geometry, material stiffness and "
            "neighbour settings";
      throw SceneError(os.str());
    }
  }
}

World continue_from_checkpoint(const Scene& scene, const std::string& path, Checkpoint* info) {
  Checkpoint ck;
  World w = CheckpointIO::load(path, &ck);
  if (info) *info = ck;
  check_compatible(scene, ck, path);
  if (!w.walls().present) throw SceneError(path + ": checkpoint holds no annular cell");
  // An adaptive skin continues from the checkpoint's (the skin of its last list, often one
  // chosen by a shear); a fixed one is the scene's.
  CheckpointIO::change_stepping(
      w, scene.integrator(), scene.num("run.dt_over_tc"),
      scene.flag("run.adapt_skin") ? w.config().skin : scene.num("run.skin"));
  w.set_threads(static_cast<int>(scene.integer("run.threads"))); // a speed, not part of the state
  return w;
}

std::uint64_t steps_for(const Scene& s, const World& w, std::uint64_t fallback) {
  if (s.integer("run.steps") > 0) return static_cast<std::uint64_t>(s.integer("run.steps"));
  if (s.num("run.time") > 0)
    return static_cast<std::uint64_t>(std::ceil(s.num("run.time") / w.dt()));
  return fallback;
}

Scene load_scene_with_overrides(const CouetteOptions& o) {
  Scene s = o.scene_path.empty() ? default_scene() : load_scene(o.scene_path);
  s.set_all(o.sets);
  if (o.steps >= 0) s.set_value("run.steps", static_cast<long long>(o.steps));
  if (o.time >= 0) {
    // run.steps wins over run.time: a --time given over a scene's run.steps would be ignored
    // (issue 20). --steps with --time is refused where they are parsed.
    if (o.steps < 0) s.set_value("run.steps", 0LL);
    s.set_value("run.time", o.time);
  }
  return s;
}

Scene load_couette_scene(const CouetteOptions& o) {
  Scene s = load_scene_with_overrides(o);
  if (s.type() != "couette")
    throw SceneError(s.source + ": scene.type: this command needs a \"couette\" scene (got \"" +
                     s.type() + "\")");
  return s;
}

static int prepare_body(World& w, const Scene& scene, const CouetteOptions& o, const fs::path& out,
                        Progress& pr, const json& layout, const json* resumed,
                        const std::string& resumed_from);

static json layout_json(const AnnulusLayout& lay) {
  return {{"Ro_rest", lay.Ro_rest},
          {"inner_wall_grains", lay.inner_grains},
          {"outer_wall_grains", lay.outer_grains},
          {"deposit_solid_fraction", lay.deposit_fraction}};
}

// The shear's steps when fixed (run.steps, run.time), else 0: the steady-state protocol.
static double shear_steps_asked(const CouetteOptions& o, const Scene& s) {
  if (o.until_steady) return 0;
  if (s.integer("run.steps") > 0) return double(s.integer("run.steps"));
  if (s.num("run.time") > 0) return std::ceil(s.num("run.time") / estimated_dt(s));
  return 0;
}

// The estimate of a run or prepare command: refused when absurd (issue 20), else its line for
// note_cost.
static std::string check_couette_cost(const CouetteOptions& o, const Scene& s, bool shear,
                                      int runs = 1) {
  CostEstimate e = estimate_couette(s, o.from.empty(), shear, shear_steps_asked(o, s), runs);
  e.what = s.source;
  return check_cost(e, o.force, o.quiet);
}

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
  return prepare_body(w, scene, o, out, pr, layout_json(lay), nullptr, "");
}

// What "equilibrium" was held to (the scene's prepare.* thresholds) and how it got there (the
// protocol's own settings; the summary's "dt" is the run's again), beside what was reached.
static json preparation_settings(const Scene& scene) {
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

// The prepare command from a built world, or from a periodic checkpoint's state (`resumed`).
static int prepare_body(World& w, const Scene& scene, const CouetteOptions& o, const fs::path& out,
                        Progress& pr, const json& layout, const json* resumed,
                        const std::string& resumed_from) {
  const auto t0 = Clock::now();
  const std::uint64_t s0 = resumed ? resumed->at("steps0").get<std::uint64_t>() : w.step_count();
  const double prior = resumed ? resumed->value("wall_seconds", 0.0) : 0.0;
  json ctx{
      {"command", "prepare"}, {"scene_source", scene.source}, {"steps0", s0}, {"layout", layout}};
  std::optional<PrepareReport> rep;
  const std::exception_ptr stopped =
      stopped_by([&] { rep = prepare_world(w, scene, pr, out, "", ctx, resumed, resumed_from); });
  pr.done();
  json j = cell_summary(scene, w, prior + since(t0), w.step_count() - s0);
  if (stopped) {
    StoppedStage st{out, std::move(j), w.step_count(), true, "prepare"};
    return fail(stopped, &st);
  }
  j.update(rep->to_json());
  j.update(preparation_settings(scene));
  j["R_i"] = w.walls().Ri;
  j["sector"] = scene.num("cell.sector");
  j.update(layout);
  const fs::path ck = out / "prepared.ckpt";
  CheckpointIO::save(w, Checkpoint{scene, R"({"stage":"prepared"})"}, ck.string());
  j["checkpoint"] = ck.string();
  write_summary(out, j);
  std::error_code ec;
  fs::remove(out / "checkpoint.ckpt", ec); // done: prepared.ckpt holds the end
  if (!o.quiet) std::printf("%s\n", j.dump(2).c_str());
  return kExitOk;
}

// A run's preparation stopped by a blow-up or a signal: reported on stderr and in summary.json
// (so a sweep or run that dies early still leaves its status behind); the exit code.
static int stopped_preparing(std::exception_ptr stopped, const Scene& scene, const fs::path& out) {
  StoppedStage st{out, json{{"type", "couette"}, {"scene", scene.source}}, std::nullopt, true,
                  "run"};
  return fail(stopped, &st);
}

// The prepared world, or nothing, with the exit code in `code`, after a blow-up or a signal
// during preparation.
static std::optional<World> start_or_report(const CouetteOptions& o, const Scene& scene,
                                            const fs::path& out, Progress& pr, json& pre,
                                            int& code) {
  std::optional<World> w;
  const std::exception_ptr stopped = stopped_by([&] { w = start_world(o, scene, out, pr, pre); });
  if (!stopped) return w;
  pr.done();
  code = stopped_preparing(stopped, scene, out);
  return std::nullopt;
}

int couette_run(const CouetteOptions& opts) {
  const Scene scene = load_couette_scene(opts);
  CouetteOptions o = opts;
  o.cost_note = check_couette_cost(o, scene, true);
  const fs::path out = o.out.empty() ? fs::path(scene.str("output.dir")) : fs::path(o.out);
  check_output_folder(out, o.force, o.from);
  clear_stale_outputs(out, o.from);
  const OutputFolderGuard guard(out.string());
  Progress pr(o.quiet, scene.num("output.progress_every"));
  json pre;
  int code = kExitOk;
  std::optional<World> w = start_or_report(o, scene, out, pr, pre, code);
  if (!w) return code;
  const auto res = shear(*w, scene, o, out, pr, "", pre, run_context(o, scene));
  if (!o.quiet && o.print_summary && res.code == kExitOk)
    std::printf("%s\n", res.summary.dump(2).c_str());
  return res.code;
}

int couette_resume(const CouetteOptions& o) {
  const fs::path dir(o.resume);
  const fs::path file = dir / "checkpoint.ckpt";
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw SceneError(dir.string() + ": --resume needs the output folder of a run (no such folder)");
  if (!fs::exists(file, ec)) {
    std::string status;
    try {
      std::ifstream in(dir / "summary.json");
      status = json::parse(in).value("status", std::string());
    } catch (const std::exception&) {}
    throw SceneError(file.string() + ": no periodic checkpoint to resume from" +
                     (status.empty()
                          ? std::string()
                          : " (the run in this folder ended with status \"" + status + "\")"));
  }
  const OutputFolderGuard guard(dir.string());
  Checkpoint ck;
  World w = CheckpointIO::load(file.string(), &ck);
  const std::string name = file.string();
  const json st = decode_run_state(ck.state, name);
  const std::string command = st.value("command", std::string()),
                    stage = st.value("stage", std::string());
  if (!o.resume_as.empty() && command != o.resume_as && (command == "run" || command == "prepare"))
    throw SceneError(dir.string() + ": holds an interrupted `couette " + command + "`, not a " +
                     o.resume_as + " (continue it with: couette " + command + " --resume " +
                     dir.string() + ")");
  Scene scene = ck.scene;
  scene.source = st.value("scene_source", name);
  try {
    scene.validate();
  } catch (const SceneError& e) {
    throw CheckpointError(name + ": checkpoint's scene is invalid (" + e.what() + ")");
  }
  if (!w.walls().present) throw CheckpointError(name + ": checkpoint holds no annular cell");
  Progress pr(o.quiet, scene.num("output.progress_every"));
  if (!o.quiet)
    pr.note("couette: resuming " + command + " (" + stage + ") from " + name + " at step " +
            std::to_string(w.step_count()));
  if (command == "prepare" && stage == "preparation")
    return prepare_body(w, scene, o, dir, pr, st.value("layout", json::object()), &st, name);
  if (command != "run" || (stage != "preparation" && stage != "shear"))
    throw CheckpointError(name + ": checkpoint's protocol state is of an unknown command or stage");
  CouetteOptions ro = o;
  ro.until_steady = st.value("until_steady", false);
  ro.layer_map = st.value("layer_map", false);
  ro.cache_dir = st.value("cache", std::string());
  json pre;
  if (stage == "preparation") {
    const std::exception_ptr stopped = stopped_by([&] {
      const auto rep = prepare_world(w, scene, pr, dir, "", run_context(ro, scene), &st, name);
      const fs::path cache =
          ro.cache_dir.empty() ? fs::path() : prepared_cache_path(scene, ro.cache_dir);
      finish_preparation(w, scene, dir, rep, st.value("wall_seconds", 0.0), cache, pr, pre);
    });
    if (stopped) {
      pr.done();
      return stopped_preparing(stopped, scene, dir);
    }
  } else {
    pre = st.value("pre", json::object());
  }
  const auto res = stage == "shear"
                       ? shear(w, scene, ro, dir, pr, "", pre, run_context(ro, scene), &st, name)
                       : shear(w, scene, ro, dir, pr, "", pre, run_context(ro, scene));
  if (!o.quiet && o.print_summary && res.code == kExitOk)
    std::printf("%s\n", res.summary.dump(2).c_str());
  return res.code;
}

// The --V values, from the highest down (the SPEC's protocol: each run from the previous
// steady state); each must be positive and have a folder V_x of its own.
static std::vector<double> sweep_speeds(const CouetteOptions& o) {
  if (o.V.empty()) throw SceneError("--V: give at least one V_theta value");
  for (double v : o.V)
    if (!(v > 0) || !std::isfinite(v))
      throw SceneError("--V: values must be positive (got " + fmt_V(v) + ")");
  std::vector<double> V = o.V;
  std::sort(V.begin(), V.end(), std::greater<>());
  // Each speed is the folder OUT/V_x (6 digits): a value given twice, or two closer than that,
  // would run into one folder and leave only the last run (issue 20).
  for (std::size_t k = 1; k < V.size(); ++k)
    if (fmt_V(V[k]) == fmt_V(V[k - 1]))
      throw SceneError("--V: " + fmt_V(V[k]) +
                       (V[k] == V[k - 1] ? " given twice"
                                         : " and a value within 6 digits of it would share the "
                                           "folder V_" +
                                               fmt_V(V[k])) +
                       " (each V_theta runs into its own folder V_x; give each once)");
  return V;
}

// A number of a summary, 0 where it is missing or null.
static double number(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : 0.0;
}

// One row of sweep.csv from a run's summary; empty fields where it has null (no fit, no
// crossing of V/10).
static std::string sweep_row(double V, const json& j) {
  auto field = [&](const char* key) -> std::string {
    if (!j.contains(key) || !j[key].is_number()) return "";
    char b[32];
    std::snprintf(b, sizeof b, "%.8g", j[key].get<double>());
    return b;
  };
  std::ostringstream row;
  row << fmt_V(V);
  for (const char* key : {"S", "S_profile", "V_plus", "S_predicted", "lambda_loc", "lambda_in",
                          "R_o_mean", "mu_min", "b", "nu_max", "a"})
    row << ',' << field(key);
  row << ',' << (j.contains("fit") ? j["fit"]["points"].get<int>() : 0) << ','
      << static_cast<int>(number(j, "samples")) << ','
      << (j.value("status", "") == "ok" ? "ok" : "error") << '\n';
  return row.str();
}

// An interrupted sweep of the same scene, speeds, overrides and start in `out`: the same command
// again continues it (issue 20) instead of refusing the folder.
static bool continues_sweep(const fs::path& out, const Scene& scene, const CouetteOptions& o,
                            const std::vector<double>& V) {
  try {
    std::ifstream in(out / "summary.json");
    const json j = json::parse(in);
    return j.value("status", "") == "interrupted" && j.value("scene", "") == scene.source &&
           j.at("V_list") == json(V) && j.at("sets") == json(o.sets) &&
           j.at("from_checkpoint") == o.from;
  } catch (const std::exception&) { return false; }
}

// A finished run of the interrupted sweep: its summary says ok and its final state loads.
static bool sweep_run_done(const fs::path& dir, json& summary) {
  try {
    std::ifstream in(dir / "summary.json");
    summary = json::parse(in);
    if (summary.value("status", "") != "ok") return false;
    (void)CheckpointIO::load((dir / "final.ckpt").string());
    return true;
  } catch (const std::exception&) { return false; }
}

// Where a continued sweep resumes the speed k0: its periodic checkpoint (with the sweep's state),
// else the previous speed's final state; nothing when it starts from the beginning.
static std::optional<World> resume_point(const fs::path& out, const std::vector<double>& V,
                                         std::size_t k0, json& pre, json& st, std::string& name) {
  const fs::path ck = out / ("V_" + fmt_V(V[k0])) / "checkpoint.ckpt";
  if (std::error_code ec; fs::exists(ck, ec)) {
    Checkpoint info;
    World w = CheckpointIO::load(ck.string(), &info);
    st = decode_run_state(info.state, ck.string());
    if (st.value("command", "") == "sweep" && st.value("stage", "") == "shear") {
      name = ck.string();
      pre = st.value("pre", json::object());
      return w;
    }
  }
  if (k0 == 0) return std::nullopt;
  const fs::path prev = out / ("V_" + fmt_V(V[k0 - 1])) / "final.ckpt";
  pre = json{{"from", prev.string()}};
  return CheckpointIO::load(prev.string());
}

int couette_sweep(const CouetteOptions& o) {
  Scene scene = load_couette_scene(o);
  const std::vector<double> V = sweep_speeds(o);
  CouetteOptions so = o;
  so.until_steady = true;
  Scene slowest = scene; // the lowest speed takes the longest: every run priced at it
  slowest.set_value("drive.V_theta", V.back());
  so.cost_note = check_couette_cost(so, slowest, true, static_cast<int>(V.size()));
  const fs::path out = o.out.empty() ? fs::path(scene.str("output.dir")) : fs::path(o.out);
  const bool again = continues_sweep(out, scene, o, V);
  if (!again) {
    check_output_folder(out, o.force, o.from);
    clear_stale_outputs(out, o.from);
  }
  const OutputFolderGuard guard(out.string());
  Progress pr(o.quiet, scene.num("output.progress_every"));
  std::string table =
      "V_theta,S,S_profile,V_plus,S_predicted,lambda_loc,lambda_in,R_o_mean,mu_min,b,nu_max,a,fit_"
      "points,samples,status\n";
  json runs = json::array(), pre, st, done;
  std::size_t k0 = 0;
  for (; again && k0 < V.size() && sweep_run_done(out / ("V_" + fmt_V(V[k0])), done); ++k0) {
    table += sweep_row(V[k0], done);
    runs.push_back({{"V_theta", V[k0]},
                    {"dir", (out / ("V_" + fmt_V(V[k0]))).string()},
                    {"S", number(done, "S")},
                    {"status", "ok"}});
  }
  int code = kExitOk;
  std::string resumed_from;
  std::optional<World> w;
  if (k0 < V.size()) {
    if (again) w = resume_point(out, V, k0, pre, st, resumed_from);
    if (!w) w = start_or_report(so, scene, out, pr, pre, code);
    if (!w) return code;
  }
  json ctx = run_context(so, scene);
  ctx["command"] = "sweep"; // what only the sweep continues: `run --resume` refuses it
  for (std::size_t k = k0; k < V.size(); ++k) {
    scene.set_value("drive.V_theta", V[k]);
    const fs::path dir = out / ("V_" + fmt_V(V[k]));
    char label[64];
    std::snprintf(label, sizeof label, "[%zu/%zu V=%s]", k + 1, V.size(), fmt_V(V[k]).c_str());
    const auto res = k == k0 && !resumed_from.empty()
                         ? shear(*w, scene, so, dir, pr, label, pre, ctx, &st, resumed_from)
                         : shear(*w, scene, so, dir, pr, label, pre, ctx);
    pre = json{{"from", (dir / "final.ckpt").string()}};
    const json& j = res.summary;
    table += sweep_row(V[k], j);
    write_file_atomic((out / "sweep.csv").string(), table);
    runs.push_back(
        {{"V_theta", V[k]}, {"dir", dir.string()}, {"S", number(j, "S")}, {"status", j["status"]}});
    if (res.code != kExitOk) {
      code = res.code;
      break;
    }
  }
  write_file_atomic((out / "sweep.csv").string(), table);
  json s{{"type", "couette"},
         {"scene", scene.source},
         {"sweep", runs},
         {"table", (out / "sweep.csv").string()},
         {"V_list", V},
         {"sets", o.sets},
         {"from_checkpoint", o.from},
         {"status", code == kExitOk ? "ok"
                    : code > 128    ? "interrupted"
                                    : "error in a run of the sweep"}};
  write_summary(out, s);
  if (!o.quiet) std::printf("%s", table.c_str());
  return code;
}

int couette_compare_sectors(const std::string& a, const std::string& b) {
  auto load = [](const std::string& dir, double& V, double& theta) {
    const fs::path d(dir);
    std::ifstream in(d / "summary.json");
    if (!in) throw SceneError(dir + ": no summary.json (not a couette run folder?)");
    json j;
    try {
      in >> j;
    } catch (const std::exception&) {
      throw SceneError((d / "summary.json").string() + ": malformed JSON");
    }
    if (!j.contains("V_theta") || !j.contains("Theta"))
      throw SceneError((d / "summary.json").string() + ": not the summary of a couette shear run");
    V = j["V_theta"].get<double>();
    theta = j["Theta"].get<double>();
    if (!fs::exists(d / "profiles.csv")) throw SceneError(dir + ": no profiles.csv");
    try {
      return read_csv((d / "profiles.csv").string());
    } catch (const std::runtime_error& e) { throw SceneError(e.what()); }
  };
  double Va, Vb, Ta, Tb;
  const auto pa = load(a, Va, Ta), pb = load(b, Vb, Tb);
  if (!pa.column("v_theta") || !pb.column("v_theta"))
    throw SceneError("profiles.csv lacks a v_theta column");
  // Appendix A: the error of the smaller sector against the larger one (the reference).
  const bool a_small = Ta <= Tb;
  const double eps = a_small ? sector_error(pa, Va, pb, Vb) : sector_error(pb, Vb, pa, Va);
  std::printf(
      "epsilon = %.6g  (Theta %s = %.6g vs Theta %s = %.6g, V_theta %.6g / %.6g; relative L1 error "
      "of V_theta - v_theta(r))\n",
      eps, a_small ? a.c_str() : b.c_str(), std::min(Ta, Tb), a_small ? b.c_str() : a.c_str(),
      std::max(Ta, Tb), Va, Vb);
  if (std::fabs(Va - Vb) > 1e-12 * std::max(1.0, std::fabs(Va)))
    std::fprintf(stderr, "couette: warning: the two runs have different V_theta\n");
  return kExitOk;
}

void set_layer_map_painter(LayerMapPainter painter) { layer_map_painter() = std::move(painter); }

} // namespace couette::app
