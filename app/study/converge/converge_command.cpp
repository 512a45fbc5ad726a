// `couette converge` and `couette converge-replot`: the study's order of work; its parts are
// the variants, their measurement and the report (converge_variant.hpp).
#include "app/study/converge/converge_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "app/run/couette_commands.hpp"
#include "app/run/interrupt.hpp"
#include "app/study/converge/converge_variant.hpp"
#include "sim/atomic_file.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace couette::app {

using namespace converge;

namespace {

// The scene every variant starts from, checked against the options (SceneError).
Scene base_scene(const ConvergeOptions& o) {
  CouetteOptions scene_only;
  scene_only.scene_path = o.scene_path;
  scene_only.sets = o.sets;
  const Scene base = load_scene_with_overrides(scene_only);
  const bool couette = base.type() == "couette";
  if (!couette && base.type() != "collision")
    throw SceneError(
        base.source +
        ": scene.type: converge measures \"collision\" and \"couette\" scenes (got \"" +
        base.type() + "\")");
  if (couette && o.from.empty())
    throw SceneError(
        "--from: a couette scene needs the checkpoint every variant starts from (couette prepare, "
        "or a sheared final.ckpt)");
  if (!couette && !o.from.empty()) throw SceneError("--from: only for a couette scene");
  if (o.vary.empty()) throw SceneError("--vary: give at least one section.key=a,b,c");
  if (o.batches < 2)
    throw SceneError("--batches: at least 2 (the scatter is measured from the batch means)");
  return base;
}

// The varied keys, each once and each a scene key.
std::vector<std::string> varied_keys(const Scene& base, const VaryLists& lists) {
  std::vector<std::string> keys;
  for (const auto& [k, vals] : lists) {
    if (std::find(keys.begin(), keys.end(), k) != keys.end())
      throw SceneError("--vary: " + k + " given twice");
    if (!base.values.count(k))
      throw SceneError("--vary: unknown key '" + k + "' (couette keys lists them)");
    // A value no scene could take (nan, abc, -1) or a key of another scene type is refused here;
    // a variant past a rule between keys (a stability limit) is reported "not run" below.
    for (const auto& x : vals) try {
        base.check_assignment(k + "=" + x);
      } catch (const SceneError& e) {
        const std::string m = e.what();
        throw SceneError("--vary" + (m.rfind("--set", 0) == 0 ? m.substr(5) : ": " + m));
      }
    keys.push_back(k);
  }
  return keys;
}

// Nothing of a stopped variant is kept: it runs again from its start.
void drop_measurements(Variant& v) {
  Variant fresh;
  fresh.keys = v.keys;
  fresh.scene = v.scene;
  fresh.is_default = v.is_default;
  fresh.dt_over_tc = v.dt_over_tc;
  fresh.status = "interrupted";
  v = std::move(fresh);
}

// Runs every variant that can run and was not kept from an interrupted converge
// (DIR/converge_state.json, written after each), with progress on stderr; the exit code so far
// (3 if one blew up), `sig` the signal that stopped it (0: none).
int run_variants(std::vector<Variant>& vs, const ConvergeOptions& o, const Scene& base,
                 bool couette, const fs::path& out, int& sig) {
  const fs::path state_file = out / "converge_state.json";
  const json key = state_key(base.source, base, o.vary, o.from, o.batches);
  json state{{"key", key}, {"variants", json::object()}};
  if (const int kept = restore_finished(vs, state_file, key); kept > 0) {
    for (const auto& v : vs)
      if (v.kept) state["variants"][v.label()] = variant_state(v);
    if (!o.quiet)
      std::fprintf(stderr, "couette: converge continues: %d of %zu variants kept from %s\n", kept,
                   vs.size(), state_file.string().c_str());
  }
  // SIGINT, SIGTERM: the running variant stops, the finished ones are kept (converge_state.json)
  // and written out, exit 130 / 143; the same command again runs the rest.
  install_interrupt_handlers();
  const bool tty = ::isatty(2) == 1;
  const double every = base.num("output.progress_every");
  const auto t_start = Clock::now();
  int code = kExitOk;
  for (std::size_t k = 0; k < vs.size(); ++k) {
    Variant& v = vs[k];
    char head[64];
    std::snprintf(head, sizeof head, "converge [%zu/%zu]", k + 1, vs.size());
    if (v.status != "ok" || v.kept) {
      if (v.kept && v.status.rfind("blow-up", 0) == 0) code = kExitBlowUp;
      if (!o.quiet)
        std::fprintf(stderr, "%s %s: %s%s\n", head, v.label().c_str(), v.status.c_str(),
                     v.kept ? " (kept from the interrupted converge)" : "");
      continue;
    }
    if ((sig = interrupt_signal()) != 0) break;
    double last = -1e9;
    const auto tv = Clock::now();
    auto progress = [&](const std::string& phase, double f) {
      if (o.quiet || since(tv) - last < (tty ? 0.5 : every)) return;
      last = since(tv);
      const double el = since(tv);
      std::fprintf(
          stderr,
          tty ? "\r%s %s: %s %5.1f%%  left %.0f s\033[K" : "%s %s: %s %5.1f%%  left %.0f s\n", head,
          v.label().c_str(), phase.c_str(), 100 * f, f > 0.02 ? el * (1 - f) / f : NAN);
      std::fflush(stderr);
    };
    try {
      if (couette) run_couette_variant(v, o.from, o.batches, progress);
      else run_collision_variant(v);
    } catch (const BlowUp& b) {
      v.status = std::string("blow-up: ") + b.what();
      code = kExitBlowUp;
    } catch (const SceneError& e) {
      v.status = std::string("not run: ") + e.what(); // a key the checkpoint cannot honour
    } catch (const Interrupted& e) {
      sig = e.signal;
      drop_measurements(v);
      if (!o.quiet)
        std::fprintf(stderr, "%s%s %s: interrupted\n", tty ? "\r\033[K" : "", head,
                     v.label().c_str());
      break;
    }
    state["variants"][v.label()] = variant_state(v);
    write_file_atomic(state_file.string(), state.dump());
    if (!o.quiet)
      std::fprintf(stderr,
                   "%s%s %s: %s, %.3g wall s, %.0f steps, %.3g particle-steps/s (%.0f s so far)\n",
                   tty ? "\r\033[K" : "", head, v.label().c_str(), v.status.c_str(), v.wall_s,
                   v.steps, v.particle_steps_per_s(), since(t_start));
  }
  return code;
}

// The cheapest variant none of whose errors is resolved, or null.
const Variant* cheapest_unresolved(const std::vector<Variant>& vs, bool couette) {
  const Variant* cheapest = nullptr;
  for (const auto& v : vs) {
    if (!v.ran || v.status != "ok" || v.any_resolved() ||
        (couette && v.err.empty() && !v.reference))
      continue;
    if (!cheapest || v.step_cost(couette) < cheapest->step_cost(couette)) cheapest = &v;
  }
  return cheapest;
}

json converge_json(const std::vector<Variant>& vs, const ConvergeOptions& o, const Scene& base,
                   std::size_t ref, const Variant* cheapest, int sig) {
  const bool couette = base.type() == "couette";
  json j;
  j["scene"] = base.source;
  j["type"] = base.type();
  if (couette) {
    j["from"] = o.from;
    j["batches"] = o.batches;
    j["reference"] = ref < vs.size() ? json(vs[ref].label()) : json(nullptr);
    j["error_measure"] =
        "|variant - reference| (scalars) or RMS over the common bins (profiles L2_*), sigma from "
        "the batch means";
  } else {
    j["error_measure"] =
        "|measured - closed form| of the clipped law; sigma: round-off, one step for the duration";
  }
  j["resolved_when_ratio_at_least"] = kResolved;
  j["sets"] = o.sets;
  j["cheapest_not_resolved"] = cheapest ? json(cheapest->label()) : json(nullptr);
  j["status"] = sig ? "interrupted" : "ok";
  if (sig) j["signal"] = sig;
  j["variants"] = json::array();
  for (const auto& v : vs) j["variants"].push_back(to_json(v));
  return j;
}

void print_front(const std::vector<Variant>& vs, const Variant* cheapest, const fs::path& out) {
  for (const auto& v : vs) {
    std::printf("%-45s %s", v.label().c_str(), v.reference ? "reference" : v.status.c_str());
    for (const auto& [n, e] : v.err) {
      if (std::isfinite(e.ratio()) && !e.resolved()) std::printf("  %s not resolved", n.c_str());
      else std::printf("  %s %.3g (%.1f x sigma)", n.c_str(), e.error, e.ratio());
    }
    std::printf("\n");
  }
  std::printf("cheapest variant with no resolved error: %s\nwrote %s/converge.{csv,json,png}\n",
              cheapest ? cheapest->label().c_str() : "none", out.string().c_str());
}

} // namespace

int couette_converge(const ConvergeOptions& o) {
  const Scene base = base_scene(o);
  const bool couette = base.type() == "couette";
  const auto lists = parse_vary(o.vary);
  const std::vector<std::string> keys = varied_keys(base, lists);
  std::vector<Variant> vs = cross_product(base, lists);
  const fs::path out =
      o.out.empty() ? fs::path(base.str("output.dir")) / "converge" : fs::path(o.out);
  fs::create_directories(out);
  int sig = 0;
  const int code = run_variants(vs, o, base, couette, out, sig);
  std::size_t ref = vs.size();
  if (couette) {
    ref = choose_reference(vs);
    if (ref < vs.size()) {
      vs[ref].reference = true;
      for (auto& v : vs)
        if (v.ran && v.status == "ok" && !v.reference) errors_against(v, vs[ref]);
    }
  }
  const Variant* cheapest = cheapest_unresolved(vs, couette);
  write_file_atomic((out / "converge.csv").string(), csv(vs, keys));
  write_json(out / "converge.json", converge_json(vs, o, base, ref, cheapest, sig));
  try {
    const std::string name = base.str("scene.name").empty() ? base.source : base.str("scene.name");
    const std::string against =
        couette ? "reference " + (ref < vs.size() ? vs[ref].label() : std::string("none"))
                : "closed forms";
    draw_png(out / "converge.png", vs, couette, name + ": error against cost (" + against + ")");
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "couette: converge.png not drawn: %s\n", e.what());
  }
  if (!o.quiet) print_front(vs, cheapest, out);
  const fs::path state_file = out / "converge_state.json";
  if (sig) {
    std::fprintf(stderr,
                 "couette: converge %s; the finished variants are kept in %s, and the same "
                 "command again runs the rest\n",
                 Interrupted(sig).what(), state_file.string().c_str());
    return 128 + sig;
  }
  std::error_code ec;
  fs::remove(state_file, ec); // complete: a rerun measures afresh
  return code;
}

// The picture again from a converge.json: the variants' costs and errors as measured, the
// defaults marked as they are now (a change of the defaults needs no rerun of the front).
int couette_converge_replot(const std::string& json_path, const std::string& png) {
  std::ifstream in(json_path);
  if (!in) throw SceneError(json_path + ": cannot be read");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw SceneError(json_path + ": not a converge.json (" + e.what() + ")");
  }
  if (!j.contains("variants") || !j["variants"].is_array() || !j.contains("type"))
    throw SceneError(json_path + ": not a converge.json (no variants)");
  const bool couette = j["type"] == "couette";
  const Scene defaults = default_scene();
  auto num = [](const json& x) { return x.is_number() ? x.get<double>() : kNaN; };
  std::vector<Variant> vs;
  try {
    for (const auto& jv : j["variants"]) {
      Variant v;
      std::vector<std::string> sets;
      for (const auto& [k, x] : jv["keys"].items()) {
        v.keys.emplace_back(k, x.get<std::string>());
        sets.push_back(k + "=" + x.get<std::string>());
      }
      v.status = jv["status"].get<std::string>();
      v.reference = jv["reference"].get<bool>();
      v.scene = defaults;
      v.is_default = v.status == "ok";
      try {
        v.scene.set_all(sets);
        for (const auto& [k, x] : v.keys)
          if (v.scene.values.at(k) != defaults.values.at(k)) v.is_default = false;
      } catch (const SceneError&) {
        v.is_default = false; // a key the defaults' gate refuses (e.g. Gear at Verlet's dt)
        v.scene = defaults;
      }
      v.ran = jv.contains("cost");
      if (v.ran) {
        const json& c = jv["cost"];
        v.steps = num(c["steps"]);
        v.sim_time = num(c["sim_time"]);
        v.travel = v.steps / num(c["steps_per_unit_travel"]);
      }
      if (jv.contains("errors"))
        for (const auto& [k, e] : jv["errors"].items())
          v.err[k] = Error{num(e["error"]), num(e["sigma"])};
      vs.push_back(std::move(v));
    }
  } catch (const json::exception& e) {
    throw SceneError(json_path + ": not a converge.json (" + e.what() + ")");
  }
  const std::string name = fs::path(j["scene"].get<std::string>()).stem().string();
  const std::string against =
      couette ? "reference " + (j["reference"].is_string() ? j["reference"].get<std::string>()
                                                           : std::string("none"))
              : "closed forms";
  draw_png(png, vs, couette, name + ": error against cost (" + against + ")");
  return COUETTE_HAVE_RENDER ? kExitOk : kExitBadInput; // core-only: nothing drawn, said so
}

} // namespace couette::app
