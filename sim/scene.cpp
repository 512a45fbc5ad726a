#include "sim/scene.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <toml++/toml.h>

#include "sim/world.hpp"

namespace couette {

const std::vector<SceneKey>& scene_schema() {
  using S = std::string;
  static const std::vector<SceneKey> schema = {
      {"scene.type", S("couette"),
       "what to build: \"couette\" (annular cell), \"box\" (grains in a box), \"collision\" (two "
       "grains, or a grain and a wall grain)"},
      {"scene.name", S(""), "label used in outputs and the window title"},
      {"grains.n", 400LL, "box: number of grains"},
      {"grains.d_min", 0.8,
       "smallest diameter (diameters uniform in [d_min, d_max], in mean diameters)"},
      {"grains.d_max", 1.2, "largest diameter"},
      {"grains.seed", 1LL, "random seed for sizes and positions"},
      {"material.mu", 0.4, "Coulomb friction coefficient (>= 0)"},
      {"material.e", 0.1,
       "normal restitution of the unclipped law, in (0, 1] (of the clipped contact itself for "
       "material.normal = \"clipped_e\")"},
      {"material.normal", S("clipped"),
       "normal force law: \"clipped\" (SPEC: Fn >= 0, damping from e by the unclipped relation, "
       "restitutes 0.25 at e = 0.1), \"unclipped\" (bare spring-dashpot, restitutes e), "
       "\"clipped_e\" (Fn >= 0, damped to restitute e, for e > 0.1353); docs/fidelity.md"},
      {"material.kt_over_kn", 0.5, "tangential over normal stiffness (>= 0)"},
      {"material.kappa", 1e4, "stiffness number kn / P (> 0)"},
      {"cell.Ri", 25.0, "couette: inner wall radius (wall grain centres), in mean diameters"},
      {"cell.n", 1500LL, "couette: number of flowing grains"},
      {"cell.sector", 0.25,
       "couette: simulated sector Theta / 2 pi, in (0, 1]; 1 is the whole ring"},
      {"cell.Ro_over_Ri", 2.0, "couette: outer over inner wall radius at rest (> 1)"},
      {"drive.V_theta", 1.0, "couette: inner wall velocity Omega Ri"},
      {"drive.P", 1.0, "couette: confining pressure on the outer wall (> 0)"},
      {"drive.gp", 10.0, "couette: outer wall damping, gp dRo/dt = sigma_rr(Ro) - P (> 0)"},
      {"prepare.approach_speed", 1.0,
       "couette preparation: inward speed of the outer wall while the deposit is loose (> 0)"},
      {"prepare.approach_fraction", 0.8,
       "couette preparation: the wall approach hands over to pressure control at this solid "
       "fraction of the deposit, in (0, 0.84) (below jamming)"},
      {"prepare.ke_per_grain", 1e-6,
       "couette preparation: equilibrium needs kinetic energy per grain below this (P d^2, > 0)"},
      {"prepare.wall_speed", 5e-4,
       "couette preparation: equilibrium needs |dRo/dt| below this (> 0)"},
      {"prepare.stress_tol", 0.01,
       "couette preparation: equilibrium needs |sigma_rr(Ro)/P - 1| below this, in (0, 1)"},
      {"prepare.window", 2.0,
       "couette preparation: the conditions must hold at every check (every 0.1) for this long (> "
       "0)"},
      {"prepare.damping_time", 1.0,
       "couette preparation: during the approach, velocities of the flowing grains relative to "
       "the wall's uniform compression decay as exp(-t / this) on top of the contacts (>= 0; 0: "
       "no drag)"},
      {"prepare.drag", S("always"),
       "couette preparation: \"always\" (drag on the absolute velocities throughout) or "
       "\"approach\" (during the approach only, relative to the wall's uniform compression; "
       "the grains stop at the hand-over): the wide cells' protocol"},
      {"prepare.gp", 0.0,
       "couette preparation: outer wall damping of the pressure control until the packing first "
       "carries P, then drive.gp (>= 0; 0: drive.gp throughout)"},
      {"prepare.dt_over_tc", 0.0,
       "couette preparation: its time step over the smallest contact time, frictionless, up to "
       "the integrator's stability limit (0: run.dt_over_tc); the run's step follows it"},
      {"prepare.max_time", 2000.0,
       "couette preparation: give up (error) after this simulated time (> 0)"},
      {"steady.transient_travel", 100.0,
       "couette steady state: inner wall travel V_theta t before measuring (>= 0)"},
      {"steady.measure_travel", 200.0,
       "couette steady state: inner wall travel over which the samples are spread (> 0)"},
      {"steady.samples", 200LL, "couette steady state: number of profile samples (>= 1)"},
      {"profile.dr_fine", 0.1,
       "couette profiles: spacing of the raw profile profiles_fine.csv, in (0, 0.5]"},
      {"profile.smooth", 3.0,
       "couette profiles: width of the central moving average of profiles.csv (>= "
       "profile.dr_fine)"},
      {"profile.dr_out", 0.5, "couette profiles: bin spacing of profiles.csv (>= profile.dr_fine)"},
      {"box.phi", 0.5, "box: solid fraction of the initial random placement, in (0, 0.75]"},
      {"box.periodic", true, "box: periodic in x and y (false: the grains fly in the open plane)"},
      {"box.speed", 1.0, "box: rms initial translational speed"},
      {"box.spin", 0.0, "box: rms initial spin"},
      {"collision.speed", 1.0, "collision: approach speed"},
      {"collision.angle", 0.0, "collision: impact angle from the normal, degrees in [0, 90)"},
      {"collision.spin", 0.0, "collision: initial spin of the incoming grain"},
      {"collision.d1", 1.0, "collision: diameter of the incoming grain"},
      {"collision.d2", 1.0, "collision: diameter of the target"},
      {"collision.target", S("grain"),
       "collision: \"grain\" (free, at rest) or \"wall\" (a glued grain of infinite mass)"},
      {"run.integrator", S("verlet"),
       "\"gear\" (four-value predictor-corrector) or \"verlet\" (velocity Verlet)"},
      {"run.dt_over_tc", 0.12,
       "time step over the smallest contact time; at most the integrator's stability limit"},
      {"run.steps", 0LL, "number of steps (0: use run.time, or the scene's own default)"},
      {"run.time", 0.0, "simulated time to run (used when run.steps is 0)"},
      {"run.skin", 0.1, "Verlet skin of the neighbour list, in mean diameters (> 0)"},
      {"run.max_overlap", 0.1, "blow-up threshold: largest overlap over mean diameter, in (0, 1]"},
      {"run.energy_ledger", false,
       "account wall work, contact dissipation and stored energy every step; residual in "
       "summary.json and energy.csv (costs nothing when false)"},
      {"run.sort_every", 50LL,
       "renumber grains along the cells every this many neighbour rebuilds (0: never)"},
      {"run.threads", 0LL,
       "threads of the step (0: every idle core, i.e. cores minus the load average, or "
       "COUETTE_THREADS when set); results are the same for any count"},
      {"output.dir", S("out"), "output folder (overridden by --out)"},
      {"output.checkpoint_every", 0LL,
       "couette: write DIR/checkpoint.ckpt (what --resume continues) every this many steps (0: by "
       "output.checkpoint_seconds only)"},
      {"output.checkpoint_seconds", 60.0,
       "couette: write DIR/checkpoint.ckpt every this many seconds of wall-clock time (0: by "
       "output.checkpoint_every only); a kill loses at most this much"},
      {"output.progress_every", 2.0, "seconds between progress lines"},
  };
  return schema;
}

namespace {
const SceneKey* find_key(const std::string& k) {
  for (const auto& s : scene_schema())
    if (s.name == k) return &s;
  return nullptr;
}

std::string type_name(const SceneValue& v) {
  switch (v.index()) {
    case 0: return "a boolean";
    case 1: return "an integer";
    case 2: return "a number";
    default: return "a string";
  }
}

// Converts a TOML node to the key's type, or says why it cannot.
SceneValue coerce(const SceneKey& key, const toml::node& node, const std::string& where) {
  const SceneError mismatch(where + ": " + key.name + ": expected " + type_name(key.fallback));
  switch (key.fallback.index()) {
    case 0:
      if (auto b = node.value_exact<bool>()) return *b;
      throw mismatch;
    case 1:
      if (auto i = node.value_exact<long long>()) return *i;
      if (auto d = node.value_exact<double>()) {
        if (std::floor(*d) == *d && std::fabs(*d) < 9e15) return static_cast<long long>(*d);
      }
      throw mismatch;
    case 2:
      if (auto d = node.value_exact<double>()) return *d;
      if (auto i = node.value_exact<long long>()) return static_cast<double>(*i);
      throw mismatch;
    default:
      if (auto s = node.value_exact<std::string>()) return *s;
      throw mismatch;
  }
}
} // namespace

Scene default_scene() {
  Scene s;
  for (const auto& k : scene_schema()) s.values[k.name] = k.fallback;
  return s;
}

double Scene::num(const std::string& key) const {
  const auto it = values.find(key);
  if (it == values.end()) throw std::logic_error("no scene key " + key);
  if (const auto* d = std::get_if<double>(&it->second)) return *d;
  if (const auto* i = std::get_if<long long>(&it->second)) return static_cast<double>(*i);
  throw std::logic_error("scene key " + key + " is not a number");
}
long long Scene::integer(const std::string& key) const {
  const auto it = values.find(key);
  if (it == values.end() || !std::holds_alternative<long long>(it->second))
    throw std::logic_error("no integer scene key " + key);
  return std::get<long long>(it->second);
}
bool Scene::flag(const std::string& key) const {
  const auto it = values.find(key);
  if (it == values.end() || !std::holds_alternative<bool>(it->second))
    throw std::logic_error("no boolean scene key " + key);
  return std::get<bool>(it->second);
}
const std::string& Scene::str(const std::string& key) const {
  const auto it = values.find(key);
  if (it == values.end() || !std::holds_alternative<std::string>(it->second))
    throw std::logic_error("no string scene key " + key);
  return std::get<std::string>(it->second);
}

Material Scene::material() const {
  Material m;
  m.mu = num("material.mu");
  m.e = bare_restitution(normal_law(), num("material.e"));
  m.kt_over_kn = num("material.kt_over_kn");
  m.kappa = num("material.kappa");
  return m;
}

NormalLaw Scene::normal_law() const {
  const std::string& l = str("material.normal");
  return l == "unclipped" ? NormalLaw::Unclipped
                          : (l == "clipped_e" ? NormalLaw::ClippedE : NormalLaw::Clipped);
}

Integrator Scene::integrator() const {
  return str("run.integrator") == "verlet" ? Integrator::Verlet : Integrator::Gear;
}

void Scene::validate() const {
  const auto bad = [&](const std::string& key, const std::string& why) {
    throw SceneError(source + ": " + key + ": " + why);
  };
  const auto positive = [&](const std::string& key) {
    const double v = num(key);
    if (!(v > 0) || !std::isfinite(v)) bad(key, "must be positive (got " + std::to_string(v) + ")");
  };
  const auto non_negative = [&](const std::string& key) {
    const double v = num(key);
    if (!(v >= 0) || !std::isfinite(v)) bad(key, "must be >= 0 (got " + std::to_string(v) + ")");
  };
  const auto one_of = [&](const std::string& key, std::initializer_list<const char*> allowed) {
    std::string list;
    for (const char* a : allowed) {
      if (str(key) == a) return;
      list += std::string(list.empty() ? "" : ", ") + "\"" + a + "\"";
    }
    bad(key, "must be one of " + list + " (got \"" + str(key) + "\")");
  };
  // Upper bounds keep a run possible on one machine (memory and time): past them a value is a
  // typo or a unit mistake, and a clear refusal beats bad_alloc or a run with no end.
  const auto at_most = [&](const std::string& key, double hi) {
    const double v = num(key);
    if (!(v <= hi)) {
      std::ostringstream os;
      os << "must be at most " << hi << " (got ";
      if (std::holds_alternative<long long>(values.at(key))) os << integer(key) << ")";
      else os << v << ")";
      bad(key, os.str());
    }
  };
  const auto at_least = [&](const std::string& key, double lo) {
    const double v = num(key);
    if (!(v >= lo)) {
      std::ostringstream os;
      os << "must be at least " << lo << " (got " << v << ")";
      bad(key, os.str());
    }
  };
  for (const auto& k : scene_schema())
    if (k.fallback.index() == 2 && !std::isfinite(num(k.name)))
      bad(k.name, "must be a finite number (got " + std::to_string(num(k.name)) + ")");
  one_of("scene.type", {"couette", "box", "collision"});
  one_of("run.integrator", {"gear", "verlet"});
  one_of("material.normal", {"clipped", "unclipped", "clipped_e"});
  one_of("collision.target", {"grain", "wall"});
  non_negative("material.mu");
  const double e = num("material.e");
  if (!(e > 0 && e <= 1)) bad("material.e", "must be in (0, 1] (got " + std::to_string(e) + ")");
  if (normal_law() == NormalLaw::ClippedE &&
      !(std::fabs(clipped_restitution(bare_restitution(NormalLaw::ClippedE, e)) - e) < 1e-6 * e))
    bad("material.e", "the clipped_e law cannot restitute " + std::to_string(e) +
                          ": an underdamped clipped dashpot restitutes at least exp(-2) = 0.1353 "
                          "(critical damping); "
                          "less needs an overdamped contact (zeta = 1.24 for 0.1), which the "
                          "damping from e cannot express");
  non_negative("material.kt_over_kn");
  positive("material.kappa");
  // kappa = kn / P: below 10 grains overlap by a tenth of a diameter under P alone.
  at_least("material.kappa", 10);
  at_most("material.kappa", 1e12);
  at_most("material.mu", 100);
  at_most("material.kt_over_kn", 10);
  positive("grains.d_min");
  positive("grains.d_max");
  if (num("grains.d_max") < num("grains.d_min")) bad("grains.d_max", "must be >= grains.d_min");
  at_most("grains.d_max", 100);
  if (integer("grains.n") < 1) bad("grains.n", "must be at least 1");
  at_most("grains.n", 1e6);
  positive("cell.Ri");
  at_least("cell.Ri", 1);
  at_most("cell.Ri", 1e4);
  if (integer("cell.n") < 1) bad("cell.n", "must be at least 1");
  at_most("cell.n", 1e6);
  const double sector = num("cell.sector");
  if (!(sector > 0 && sector <= 1))
    bad("cell.sector", "must be in (0, 1] (got " + std::to_string(sector) + ")");
  if (!(num("cell.Ro_over_Ri") > 1)) bad("cell.Ro_over_Ri", "must be > 1");
  at_most("cell.Ro_over_Ri", 10);
  if (!(std::fabs(num("drive.V_theta")) <= 100))
    bad("drive.V_theta", "must be in [-100, 100] (sqrt(P/m) units)");
  positive("drive.P");
  at_most("drive.P", 1e6);
  positive("drive.gp");
  at_most("drive.gp", 1e9);
  positive("prepare.approach_speed");
  at_most("prepare.approach_speed", 100);
  const double af = num("prepare.approach_fraction");
  if (!(af > 0 && af < 0.84))
    bad("prepare.approach_fraction",
        "must be in (0, 0.84): below the jamming fraction of the deposit");
  positive("prepare.ke_per_grain");
  positive("prepare.wall_speed");
  at_most("prepare.ke_per_grain", 1e6);
  at_most("prepare.wall_speed", 100);
  const double tol = num("prepare.stress_tol");
  if (!(tol > 0 && tol < 1)) bad("prepare.stress_tol", "must be in (0, 1)");
  positive("prepare.window");
  positive("prepare.max_time");
  at_most("prepare.max_time", 1e7);
  at_most("prepare.window", 1e6);
  non_negative("prepare.damping_time");
  non_negative("prepare.dt_over_tc");
  non_negative("prepare.gp");
  one_of("prepare.drag", {"always", "approach"});
  at_most("prepare.gp", 1e9);
  {
    Material frictionless = material();
    frictionless.mu = 0;
    const double prep_limit = World::max_dt_over_tc(integrator(), frictionless,
                                                    normal_law() == NormalLaw::ClippedE ? e : 0.0);
    if (num("prepare.dt_over_tc") > prep_limit)
      bad("prepare.dt_over_tc", "must not exceed the frictionless stability limit of the " +
                                    str("run.integrator") + " integrator, " +
                                    std::to_string(prep_limit) + " (got " +
                                    std::to_string(num("prepare.dt_over_tc")) + ")");
  }
  at_most("prepare.damping_time", 1e6);
  non_negative("steady.transient_travel");
  positive("steady.measure_travel");
  at_most("steady.transient_travel", 1e7);
  at_most("steady.measure_travel", 1e7);
  if (integer("steady.samples") < 1) bad("steady.samples", "must be at least 1");
  at_most("steady.samples", 1e6);
  const double drf = num("profile.dr_fine");
  if (!(drf >= 0.01 && drf <= 0.5))
    bad("profile.dr_fine",
        "must be in [0.01, 0.5] (the wall layering needs bins of 0.5 d or finer)");
  if (!(num("profile.smooth") >= drf)) bad("profile.smooth", "must be >= profile.dr_fine");
  if (!(num("profile.dr_out") >= drf)) bad("profile.dr_out", "must be >= profile.dr_fine");
  at_most("profile.smooth", 1000);
  at_most("profile.dr_out", 1000);
  const double phi = num("box.phi");
  if (!(phi > 0 && phi <= 0.75))
    bad("box.phi", "must be in (0, 0.75] (got " + std::to_string(phi) + ")");
  non_negative("box.speed");
  non_negative("box.spin");
  at_most("box.speed", 1e3);
  at_most("box.spin", 1e3);
  positive("collision.speed");
  at_most("collision.speed", 1e3);
  const double angle = num("collision.angle");
  if (!(angle >= 0 && angle < 90)) bad("collision.angle", "must be in [0, 90) degrees");
  if (!(std::fabs(num("collision.spin")) <= 1e3)) bad("collision.spin", "must be in [-1000, 1000]");
  positive("collision.d1");
  positive("collision.d2");
  at_most("collision.d1", 100);
  at_most("collision.d2", 100);
  positive("run.dt_over_tc");
  const double limit = World::max_dt_over_tc(integrator(), material(),
                                             normal_law() == NormalLaw::ClippedE ? e : 0.0);
  if (num("run.dt_over_tc") > limit) {
    std::ostringstream os;
    os << "must not exceed the stability limit of the " << str("run.integrator")
       << " integrator for e = " << e << " (" << str("material.normal") << " law)"
       << (material().mu > 0 ? " with friction" : "") << ", " << limit << " (got "
       << num("run.dt_over_tc") << ")";
    bad("run.dt_over_tc", os.str());
  }
  if (integer("run.steps") < 0) bad("run.steps", "must be >= 0");
  at_most("run.steps", 1e12);
  non_negative("run.time");
  at_most("run.time", 1e9);
  positive("run.skin");
  at_most("run.skin", 10);
  const double mo = num("run.max_overlap");
  if (!(mo > 0 && mo <= 1)) bad("run.max_overlap", "must be in (0, 1]");
  if (integer("run.sort_every") < 0) bad("run.sort_every", "must be >= 0");
  at_most("run.sort_every", 1e9); // the configuration holds it in 32 bits
  if (integer("run.threads") < 0 || integer("run.threads") > 1024)
    bad("run.threads", "must be in [0, 1024]");
  if (integer("output.checkpoint_every") < 0) bad("output.checkpoint_every", "must be >= 0");
  at_most("output.checkpoint_every", 1e12);
  non_negative("output.checkpoint_seconds");
  at_most("output.checkpoint_seconds", 1e9);
  positive("output.progress_every");
  at_most("output.progress_every", 1e6);
}

void Scene::set_value(const std::string& key, SceneValue v) {
  const SceneKey* k = find_key(key);
  if (!k) throw SceneError(source + ": unknown key '" + key + "'");
  if (v.index() == 1 && k->fallback.index() == 2) v = static_cast<double>(std::get<long long>(v));
  if (v.index() != k->fallback.index())
    throw SceneError(source + ": " + key + ": expected " + type_name(k->fallback));
  auto previous = values[key];
  values[key] = std::move(v);
  try {
    validate();
  } catch (...) {
    values[key] = previous;
    throw;
  }
}

void Scene::set(const std::string& assignment) { assign(assignment, true); }

void Scene::set_all(const std::vector<std::string>& assignments) {
  const auto before = values;
  try {
    for (const auto& a : assignments) assign(a, false);
    validate();
  } catch (...) {
    values = before;
    throw;
  }
}

void Scene::assign(const std::string& assignment, bool check) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw SceneError("--set " + assignment + ": expected section.key=value");
  const std::string key = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  const SceneKey* k = find_key(key);
  if (!k) throw SceneError("--set: unknown key '" + key + "'");
  toml::table t;
  try {
    t = toml::parse("v = " + text);
  } catch (const toml::parse_error&) {
    t = toml::table{{"v", text}}; // a bare word: take it as a string
  }
  SceneValue v = coerce(*k, *t.get("v"), "--set " + key);
  if (check) set_value(key, std::move(v));
  else values[key] = std::move(v);
}

Scene parse_scene(const std::string& text, const std::string& source) {
  Scene s = default_scene();
  s.source = source;
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& err) {
    const auto& b = err.source().begin;
    throw SceneError(source + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) +
                     ": malformed TOML: " + std::string(err.description()));
  }
  for (const auto& [section, node] : root) {
    const std::string sec(section.str());
    const toml::table* tab = node.as_table();
    if (!tab) throw SceneError(source + ": '" + sec + "' must be a [section], not a top-level key");
    for (const auto& [key, value] : *tab) {
      const std::string full = sec + "." + std::string(key.str());
      const SceneKey* k = find_key(full);
      if (!k) throw SceneError(source + ": unknown key '" + full + "'");
      s.values[full] = coerce(*k, value, source);
    }
  }
  s.validate();
  return s;
}

Scene load_scene(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw SceneError(path + ": is a folder, not a scene file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path + ": cannot open scene file");
  std::ostringstream os;
  os << in.rdbuf();
  return parse_scene(os.str(), path);
}

std::string describe_schema() {
  std::ostringstream os;
  for (const auto& k : scene_schema()) {
    os << k.name << " = ";
    std::visit(
        [&](const auto& v) {
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, std::string>) os << '"' << v << '"';
          else if constexpr (std::is_same_v<T, bool>) os << (v ? "true" : "false");
          else os << v;
        },
        k.fallback);
    os << "\n    " << k.doc << "\n";
  }
  return os.str();
}

} // namespace couette
