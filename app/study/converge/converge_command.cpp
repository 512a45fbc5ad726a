#include "app/study/converge/converge_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/run/couette_commands.hpp"
#if COUETTE_HAVE_RENDER
#include "render/plot_image.hpp"
#endif
#include "sim/builders.hpp"
#include "sim/checkpoint.hpp"
#include "sim/protocol.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace couette::app {

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// An error is "resolved" when it is at least this many times its statistical uncertainty
// (two standard errors: a difference of pure noise passes it about one time in twenty).
constexpr double kResolved = 2.0;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
// The process's CPU seconds: the cost figure that load on a shared machine barely changes
// (with run.threads = 1, the stepping thread's time).
double cpu_seconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

struct Measured {
  double value = kNaN, se = kNaN; // mean and its standard error
};
// A radial profile averaged over batches: mean and standard error per bin.
struct ProfileStat {
  std::vector<double> r, mean, se;
};
struct Error {
  double error = kNaN, sigma = kNaN; // |variant - reference| and its uncertainty
  double ratio() const { return sigma > 0 ? error / sigma : kNaN; }
  bool resolved() const { return std::isfinite(ratio()) && ratio() >= kResolved; }
};

struct Variant {
  std::vector<std::pair<std::string, std::string>> keys; // the varied keys' values
  Scene scene;
  std::string status = "ok";
  bool ran = false, is_default = false, reference = false;
  double wall_s = kNaN, cpu_s = kNaN, sim_time = kNaN, travel = kNaN, steps = 0, rebuilds = 0,
         n_free = 0, dt_over_tc = kNaN;
  std::map<std::string, Measured> obs;
  std::map<std::string, ProfileStat> profiles;
  std::map<std::string, Error> err;
  std::string label() const {
    std::string s;
    for (const auto& [k, v] : keys) s += (s.empty() ? "" : " ") + k + "=" + v;
    return s.empty() ? "(scene as given)" : s;
  }
  double cost_per_time() const { return sim_time > 0 ? wall_s / sim_time : kNaN; }
  // The cost the front is drawn and chosen against: steps per unit of wall travel (couette) or of
  // simulated time (collision). Deterministic, unlike wall seconds on a shared machine (those
  // are in the CSV and JSON); Gear's step costs a little more than Verlet's, so it favours Gear.
  double step_cost(bool couette) const {
    const double per = couette ? travel : sim_time;
    return per > 0 ? steps / per : kNaN;
  }
  double cost_per_travel() const { return travel > 0 ? wall_s / travel : kNaN; }
  double cpu_per_travel() const { return travel > 0 ? cpu_s / travel : kNaN; }
  double particle_steps_per_s() const { return wall_s > 0 ? n_free * steps / wall_s : kNaN; }
  double worst_ratio() const {
    double w = kNaN;
    for (const auto& [k, e] : err)
      if (std::isfinite(e.ratio())) w = std::isfinite(w) ? std::max(w, e.ratio()) : e.ratio();
    return w;
  }
  bool any_resolved() const {
    for (const auto& [k, e] : err)
      if (e.resolved()) return true;
    return false;
  }
};

std::vector<std::pair<std::string, std::vector<std::string>>> parse_vary(
    const std::vector<std::string>& vary) {
  std::vector<std::pair<std::string, std::vector<std::string>>> out;
  for (const auto& v : vary) {
    const auto eq = v.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == v.size())
      throw SceneError("--vary " + v + ": expected section.key=a,b,c");
    std::vector<std::string> vals;
    std::stringstream ss(v.substr(eq + 1));
    std::string item;
    while (std::getline(ss, item, ',')) {
      if (item.empty()) throw SceneError("--vary " + v + ": empty value in the list");
      vals.push_back(item);
    }
    out.emplace_back(v.substr(0, eq), vals);
  }
  return out;
}

// Every combination of the lists, the last key varying fastest.
std::vector<Variant> cross_product(
    const Scene& base, const std::vector<std::pair<std::string, std::vector<std::string>>>& lists) {
  std::vector<Variant> out(1);
  for (const auto& [key, vals] : lists) {
    std::vector<Variant> next;
    for (const auto& v : out)
      for (const auto& x : vals) {
        Variant n = v;
        n.keys.emplace_back(key, x);
        next.push_back(n);
      }
    out = std::move(next);
  }
  const Scene defaults = default_scene();
  for (auto& v : out) {
    v.scene = base;
    v.is_default = true;
    try {
      // All of a variant's keys at once: Gear at dt/tc = 0.02 is valid although Gear alone at
      // the default dt is past its limit.
      std::vector<std::string> sets;
      for (const auto& [k, x] : v.keys) sets.push_back(k + "=" + x);
      v.scene.set_all(sets);
      for (const auto& [k, x] : v.keys)
        if (v.scene.values.at(k) != defaults.values.at(k)) v.is_default = false;
    } catch (const SceneError& e) {
      v.status =
          std::string("not run: ") + e.what(); // the scene gate: past a stability limit, bad value
      v.is_default = false;
    }
    v.dt_over_tc = v.scene.num("run.dt_over_tc");
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Collision: errors against the closed forms of the contact law.

// Rebound spin in gross sliding (|Ft| = mu Fn throughout): the tangential impulse is mu times
// the normal one, Jn = m_ij (1 + e) vn, so w' = w - mu Jn R1 / I1 = w - 2 mu m_ij (1 + e) vn / (m1 R1).
// Exact for the elastic law only (e = 1): Fn then starts from 0 and the contact slips from the
// first step when kt vt > mu kn vn; with a dashpot Fn starts at gn vn and the contact sticks
// first. It keeps slipping the same way to the end when the contact point's relative speed,
// which changes by 3 Jt / m_ij for disks, stays positive: vt0 > 3 mu (1 + e) vn. NaN otherwise.
double sliding_rebound_spin(const Collision& c, const Material& mat) {
  const double a = c.angle_deg * std::numbers::pi / 180;
  const double vn = c.speed * std::cos(a), vt = c.speed * std::sin(a) + c.spin * c.d1 / 2;
  const double m1 = c.d1 * c.d1, m2 = c.d2 * c.d2;
  const double mij = c.wall_target ? m1 : m1 * m2 / (m1 + m2);
  if (mat.e != 1 || !(mat.mu > 0) || !(mat.kt() * vt > mat.mu * mat.kn() * vn) ||
      !(vt > 6 * mat.mu * vn))
    return kNaN;
  return c.spin - 4 * mat.mu * mij * vn / (m1 * c.d1 / 2);
}

// How long the clipped contact overlaps: the force vanishes at t* (clipped_contact_time), then
// the grains fly apart freely until the overlap closes, t* + h(t*) / |dh/dt(t*)| with the damped
// oscillator h = v0 / wd exp(-zeta w0 t) sin(wd t) (tests/test_collisions.cpp derives it).
double clipped_overlap_time(double kn, double mij, double e) {
  const double ts = clipped_contact_time(kn, mij, e), z = damping_ratio(e),
               w0 = std::sqrt(kn / mij);
  const double wd = w0 * std::sqrt(1 - z * z), decay = std::exp(-z * w0 * ts);
  const double h = decay * std::sin(wd * ts) / wd,
               hdot = decay * (std::cos(wd * ts) - z * w0 / wd * std::sin(wd * ts));
  return ts + h / -hdot;
}

void run_collision_variant(Variant& v) {
  const Collision c = collision_spec(v.scene);
  const World start = build_collision(v.scene);
  World w = start;
  const auto t0 = Clock::now();
  const CollisionResult res = run_collision(w);
  // One collision takes milliseconds: repeat it (the same deterministic run) for the timing.
  int repeats = 1;
  while (since(t0) < 0.2 && repeats < 1000) {
    World again = start;
    run_collision(again);
    ++repeats;
  }
  v.wall_s = since(t0) / repeats;
  v.ran = true;
  v.steps = double(res.steps);
  v.sim_time = w.time();
  v.rebuilds = double(w.rebuilds());
  v.n_free = double(w.grains().n_free);
  if (!res.separated) v.status = "the grains did not separate";
  const Material mat = v.scene.material();
  const double e_clip = clipped_restitution(mat.e);
  const double m1 = c.d1 * c.d1, m2 = c.d2 * c.d2, mij = c.wall_target ? m1 : m1 * m2 / (m1 + m2);
  const double t_exact = clipped_overlap_time(mat.kn(), mij, mat.e);
  // The collision is deterministic: the only uncertainty is that of the measurement itself,
  // round-off for the velocities and one step for the duration (counted in whole steps).
  auto rel_roundoff = [](double x) { return 1e-12 * std::max(1.0, std::fabs(x)); };
  v.obs["restitution"] = {res.restitution, rel_roundoff(e_clip)};
  v.obs["contact_duration"] = {res.contact_duration, w.dt()};
  v.err["restitution"] = {std::fabs(res.restitution - e_clip), rel_roundoff(e_clip)};
  v.err["contact_duration"] = {std::fabs(res.contact_duration - t_exact), w.dt()};
  const double spin = sliding_rebound_spin(c, mat);
  if (std::isfinite(spin)) {
    v.obs["rebound_spin"] = {res.rebound_spin, rel_roundoff(spin)};
    v.err["rebound_spin"] = {std::fabs(res.rebound_spin - spin), rel_roundoff(spin)};
  }
}

// ---------------------------------------------------------------------------------------------
// Annular cell: transient, then batches of the measurement; scatter from the batch means.

struct Batch {
  std::map<std::string, double> scalars;
  std::map<std::string, ProfileStat> profiles; // mean only
};

Batch measure_batch(const ShearRun& run) {
  Batch b;
  const auto r = run.result();
  const auto& a = r.analysis;
  b.scalars["S"] = run.S_mean();
  b.scalars["S_profile"] = a.S_profile;
  b.scalars["lambda_loc"] = a.lambda_loc >= 0 ? a.lambda_loc : kNaN;
  b.scalars["mu_min"] = a.fit.mu.ok() ? a.fit.mu.intercept : kNaN;
  b.scalars["b"] = a.fit.mu.ok() ? a.fit.mu.slope : kNaN;
  b.scalars["nu_max"] = a.fit.nu.ok() ? a.fit.nu.intercept : kNaN;
  b.scalars["a"] = a.fit.nu.ok() ? -a.fit.nu.slope : kNaN;
  const auto* rr = r.smooth.column("r");
  const double V = run.params().V_theta;
  for (const char* name : {"v_theta", "nu", "mu_eff"}) {
    const auto* c = r.smooth.column(name);
    if (!rr || !c) continue;
    ProfileStat p;
    p.r = *rr;
    p.mean = *c;
    if (std::string(name) == "v_theta")
      for (double& x : p.mean) x /= V;
    b.profiles[std::string(name) == "v_theta" ? "v_theta_over_V" : name] = p;
  }
  return b;
}

// Mean and standard error of the batch means (NaN when a batch has none).
void combine(Variant& v, const std::vector<Batch>& batches) {
  const double n = double(batches.size());
  for (const auto& [name, x0] : batches.front().scalars) {
    double s = 0, s2 = 0;
    bool ok = true;
    for (const auto& b : batches) {
      const double x = b.scalars.at(name);
      ok = ok && std::isfinite(x);
      s += x;
      s2 += x * x;
    }
    const double m = s / n;
    v.obs[name] =
        ok ? Measured{m,
                      n > 1 ? std::sqrt(std::max(0.0, (s2 / n - m * m) * n / (n - 1)) / n) : kNaN}
           : Measured{};
  }
  for (const auto& [name, p0] : batches.front().profiles) {
    std::size_t bins = p0.r.size();
    for (const auto& b : batches) bins = std::min(bins, b.profiles.at(name).r.size());
    ProfileStat out;
    for (std::size_t k = 0; k < bins; ++k) {
      double s = 0, s2 = 0;
      for (const auto& b : batches) {
        const double x = b.profiles.at(name).mean[k];
        s += x;
        s2 += x * x;
      }
      const double m = s / n;
      out.r.push_back(p0.r[k]);
      out.mean.push_back(m);
      out.se.push_back(n > 1 ? std::sqrt(std::max(0.0, (s2 / n - m * m) * n / (n - 1)) / n) : kNaN);
    }
    v.profiles[name] = out;
  }
}

template <class Report> void drive(ShearRun& run, Report report) {
  while (!run.done()) {
    run.advance(500);
    report(run);
  }
}

void run_couette_variant(Variant& v, const std::string& from, int batches,
                         const std::function<void(const std::string&, double)>& progress) {
  World w = continue_from_checkpoint(v.scene, from);
  w.walls_mut().P = v.scene.num("drive.P");
  w.walls_mut().gp = v.scene.num("drive.gp");
  const ShearParams base = shear_params(v.scene, true, 0);
  const ProfileOptions popt = profile_options(v.scene);
  const double step_travel = std::fabs(base.V_theta) * w.dt();
  const double total_travel = base.transient_travel + base.measure_travel;
  const std::uint64_t s0 = w.step_count(), r0 = w.rebuilds();
  const double t_sim0 = w.time();
  const auto t0 = Clock::now();
  const double c0 = cpu_seconds();
  double travel_done = 0;
  bool in_transient = base.transient_travel > 0;
  auto report = [&](const ShearRun& r) {
    progress(in_transient ? "transient" : "measuring",
             (travel_done + r.wall_travel()) / total_travel);
  };
  if (base.transient_travel > 0) {
    ShearParams p = base;
    p.fixed_steps = static_cast<std::uint64_t>(std::ceil(base.transient_travel / step_travel));
    p.samples = 1;
    ShearRun transient(w, p, popt);
    drive(transient, report);
    travel_done += transient.wall_travel();
    in_transient = false;
  }
  std::vector<Batch> measured;
  for (int b = 0; b < batches; ++b) {
    ShearParams p = base;
    p.transient_travel = 0;
    p.measure_travel = base.measure_travel / batches;
    p.samples = std::max(1, base.samples / batches);
    ShearRun run(w, p, popt);
    drive(run, report);
    travel_done += run.wall_travel();
    measured.push_back(measure_batch(run));
  }
  v.wall_s = since(t0);
  v.cpu_s = cpu_seconds() - c0;
  v.ran = true;
  v.steps = double(w.step_count() - s0);
  v.rebuilds = double(w.rebuilds() - r0);
  v.sim_time = w.time() - t_sim0;
  v.travel = std::fabs(base.V_theta) * v.sim_time;
  v.n_free = double(w.grains().n_free);
  combine(v, measured);
}

// The most accurate variant: the smallest dt, Gear before Verlet (higher order), then the first.
std::size_t choose_reference(const std::vector<Variant>& vs) {
  std::size_t best = vs.size();
  for (std::size_t k = 0; k < vs.size(); ++k) {
    if (!vs[k].ran || vs[k].status != "ok") continue;
    if (best == vs.size()) {
      best = k;
      continue;
    }
    const auto& a = vs[k];
    const auto& b = vs[best];
    if (a.dt_over_tc < b.dt_over_tc ||
        (a.dt_over_tc == b.dt_over_tc && a.scene.integrator() == Integrator::Gear &&
         b.scene.integrator() != Integrator::Gear))
      best = k;
  }
  return best;
}

void errors_against(Variant& v, const Variant& ref) {
  for (const auto& [name, m] : v.obs) {
    const auto it = ref.obs.find(name);
    if (it == ref.obs.end()) continue;
    v.err[name] = {std::fabs(m.value - it->second.value), std::hypot(m.se, it->second.se)};
  }
  // L2 (root-mean-square over the bins both have) of the profile difference; its noise level is
  // the root-mean-square of the combined standard errors (what two noisy copies of one profile
  // would give).
  for (const auto& [name, p] : v.profiles) {
    const auto it = ref.profiles.find(name);
    if (it == ref.profiles.end()) continue;
    const ProfileStat& q = it->second;
    double d2 = 0, s2 = 0;
    int n = 0;
    for (std::size_t k = 0; k < std::min(p.r.size(), q.r.size()); ++k) {
      if (std::fabs(p.r[k] - q.r[k]) > 1e-9) break; // bins past the shorter grid
      if (!std::isfinite(p.mean[k]) || !std::isfinite(q.mean[k]) || !std::isfinite(p.se[k]) ||
          !std::isfinite(q.se[k]))
        continue;
      d2 += (p.mean[k] - q.mean[k]) * (p.mean[k] - q.mean[k]);
      s2 += p.se[k] * p.se[k] + q.se[k] * q.se[k];
      ++n;
    }
    if (n > 0) v.err["L2_" + name] = {std::sqrt(d2 / n), std::sqrt(s2 / n)};
  }
}

// ---------------------------------------------------------------------------------------------
// Outputs

std::string num(double x) {
  if (!std::isfinite(x)) return "";
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

std::vector<std::string> error_names(const std::vector<Variant>& vs) {
  std::vector<std::string> names;
  for (const auto& v : vs)
    for (const auto& [k, e] : v.err)
      if (std::find(names.begin(), names.end(), k) == names.end()) names.push_back(k);
  return names;
}

std::string csv(const std::vector<Variant>& vs, const std::vector<std::string>& keys) {
  const auto names = error_names(vs);
  std::ostringstream os;
  for (const auto& k : keys) os << k << ',';
  os << "status,reference,default,steps,sim_time,wall_s,wall_s_per_time,wall_s_per_travel,particle_"
        "steps_per_s,rebuilds,cpu_s,cpu_s_per_travel";
  for (const auto& n : names)
    os << ',' << n << "_value," << n << "_se," << n << "_error," << n << "_sigma," << n << "_ratio,"
       << n << "_resolved";
  os << ",worst_ratio\n";
  for (const auto& v : vs) {
    for (const auto& [k, x] : v.keys) os << x << ',';
    std::string st = v.status;
    std::replace(st.begin(), st.end(), ',', ';');
    std::replace(st.begin(), st.end(), '"', '\'');
    os << '"' << st << "\"," << v.reference << ',' << v.is_default << ',' << v.steps << ','
       << num(v.sim_time) << ',' << num(v.wall_s) << ',' << num(v.cost_per_time()) << ','
       << num(v.cost_per_travel()) << ',' << num(v.particle_steps_per_s()) << ',' << v.rebuilds
       << ',' << num(v.cpu_s) << ',' << num(v.cpu_per_travel());
    for (const auto& n : names) {
      const auto o = v.obs.find(n.rfind("L2_", 0) == 0 ? std::string() : n);
      const auto e = v.err.find(n);
      os << ',' << (o != v.obs.end() ? num(o->second.value) : "") << ','
         << (o != v.obs.end() ? num(o->second.se) : "");
      if (e == v.err.end()) os << ",,,,";
      else
        os << ',' << num(e->second.error) << ',' << num(e->second.sigma) << ','
           << num(e->second.ratio()) << ','
           << (std::isfinite(e->second.ratio())
                   ? (e->second.resolved() ? "resolved" : "not resolved")
                   : "");
    }
    os << ',' << num(v.worst_ratio()) << '\n';
  }
  return os.str();
}

json to_json(const Variant& v) {
  json j;
  for (const auto& [k, x] : v.keys) j["keys"][k] = x;
  j["status"] = v.status;
  j["reference"] = v.reference;
  j["default"] = v.is_default;
  if (!v.ran) return j;
  auto n = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
  j["cost"] = {{"steps", v.steps},
               {"sim_time", n(v.sim_time)},
               {"wall_seconds", n(v.wall_s)},
               {"cpu_seconds", n(v.cpu_s)},
               {"cpu_seconds_per_unit_travel", n(v.cpu_per_travel())},
               {"wall_seconds_per_unit_time", n(v.cost_per_time())},
               {"wall_seconds_per_unit_travel", n(v.cost_per_travel())},
               {"particle_steps_per_second", n(v.particle_steps_per_s())},
               {"neighbour_rebuilds", v.rebuilds},
               {"steps_per_unit_travel", n(v.travel > 0 ? v.steps / v.travel : kNaN)}};
  for (const auto& [k, m] : v.obs)
    j["observables"][k] = {{"value", n(m.value)}, {"standard_error", n(m.se)}};
  for (const auto& [k, e] : v.err)
    j["errors"][k] = {
        {"error", n(e.error)},
        {"sigma", n(e.sigma)},
        {"ratio", n(e.ratio())},
        {"verdict", std::isfinite(e.ratio()) ? (e.resolved() ? "resolved" : "not resolved")
                                             : "no uncertainty"}};
  j["worst_ratio"] = n(v.worst_ratio());
  return j;
}

#if COUETTE_HAVE_RENDER
// Curves: one per combination of the varied keys other than the time step (one per integrator
// when those are the two varied), points in order of cost.
std::map<std::string, std::vector<const Variant*>> curves(const std::vector<Variant>& vs) {
  std::map<std::string, std::vector<const Variant*>> out;
  for (const auto& v : vs) {
    if (!v.ran || v.status != "ok") continue;
    std::string label;
    for (const auto& [k, x] : v.keys)
      if (k != "run.dt_over_tc")
        label += (label.empty() ? "" : ", ") + (k == "run.integrator" ? x : k + "=" + x);
    if (label.empty()) label = to_string(v.scene.integrator());
    out[label].push_back(&v);
  }
  return out;
}

void draw_png(const fs::path& png, const std::vector<Variant>& vs, bool couette,
              const std::string& title) {
  const auto names = error_names(vs);
  const auto groups = curves(vs);
  const ImU32 colours[] = {IM_COL32(31, 90, 180, 255), IM_COL32(220, 110, 20, 255),
                           IM_COL32(40, 150, 60, 255), IM_COL32(150, 50, 160, 255),
                           IM_COL32(180, 40, 40, 255)};
  auto cost = [&](const Variant& v) { return v.step_cost(couette); };
  const std::string xlabel =
      couette ? "steps per unit wall travel" : "steps per unit simulated time";
  auto panel = [&](const std::string& ptitle, const std::string& ylabel, auto value, auto sigma,
                   double band) {
    PlotSpec p;
    p.title = ptitle;
    p.ylabel = ylabel;
    p.xlabel = xlabel;
    p.logx = p.logy = true;
    p.band_top = band;
    double lo = std::isfinite(band) ? band : 1e300, hi = std::isfinite(band) ? band : -1e300;
    Series def;
    def.markers = true;
    def.thickness = 14;
    def.colour = IM_COL32(0, 0, 0, 255);
    def.label = "default";
    int c = 0;
    for (const auto& [label, pts0] : groups) {
      auto pts = pts0;
      std::sort(pts.begin(), pts.end(),
                [&](const Variant* a, const Variant* b) { return cost(*a) < cost(*b); });
      Series line, dots;
      ErrorBars bars;
      line.colour = dots.colour = bars.colour = colours[c++ % 5];
      dots.markers = true;
      dots.thickness = 6;
      line.label = label;
      for (const Variant* v : pts) {
        const double y = value(*v), s = sigma(*v);
        if (!std::isfinite(y) || !(y > 0)) continue;
        line.x.push_back(cost(*v));
        line.y.push_back(y);
        dots.x.push_back(cost(*v));
        dots.y.push_back(y);
        bars.x.push_back(cost(*v));
        bars.y.push_back(y);
        bars.err.push_back(s);
        lo = std::min(lo, std::isfinite(s) && y - s > 0 ? std::min(y, y - s) : y);
        hi = std::max(hi, std::isfinite(s) ? y + s : y);
        if (v->is_default) {
          def.x.push_back(cost(*v));
          def.y.push_back(y);
        }
      }
      p.series.push_back(line);
      p.series.push_back(dots);
      p.error_bars.push_back(bars);
    }
    if (!def.x.empty()) p.series.insert(p.series.begin(), def);
    if (lo < hi) {
      p.ymin = lo / 3;
      p.ymax = hi * 3;
    }
    double x0 = 1e300, x1 = -1e300;
    for (const auto& v : vs)
      if (v.ran && std::isfinite(cost(v))) {
        x0 = std::min(x0, cost(v));
        x1 = std::max(x1, cost(v));
      }
    if (x0 < x1) {
      p.xmin = x0 / 1.5;
      p.xmax = x1 * 1.5;
    }
    return p;
  };
  std::vector<PlotSpec> plots;
  if (couette)
    plots.push_back(panel(
        "worst error / uncertainty", "band: < 2", [](const Variant& v) { return v.worst_ratio(); },
        [](const Variant&) { return kNaN; }, kResolved));
  for (const auto& n : names) {
    // The band: errors below twice the typical uncertainty are not resolved.
    std::vector<double> sig;
    for (const auto& v : vs)
      if (auto it = v.err.find(n); it != v.err.end() && std::isfinite(it->second.sigma))
        sig.push_back(it->second.sigma);
    double band = kNaN;
    // A collision's restitution and spin are deterministic: their uncertainty is round-off, no band.
    if (!sig.empty() && (couette || n == "contact_duration")) {
      std::nth_element(sig.begin(), sig.begin() + sig.size() / 2, sig.end());
      band = kResolved * sig[sig.size() / 2];
    }
    plots.push_back(panel(
        n, couette ? "|error| vs reference" : "|error| vs closed form",
        [n](const Variant& v) {
          auto it = v.err.find(n);
          return it == v.err.end() ? kNaN : it->second.error;
        },
        [n](const Variant& v) {
          auto it = v.err.find(n);
          return it == v.err.end() ? kNaN : it->second.sigma;
        },
        band));
  }
  const int columns = plots.size() > 6 ? 4 : (plots.size() > 2 ? 3 : int(plots.size()));
  const int rows = int((plots.size() + columns - 1) / columns);
  write_plot_grid_png(png, plots, columns, title, 480 * columns, 60 + 380 * rows);
}
#else
// A core-only build (COUETTE_BUILD_RENDER=OFF) writes the CSV and JSON; the picture needs OSMesa.
void draw_png(const fs::path& png, const std::vector<Variant>&, bool, const std::string&) {
  std::fprintf(
      stderr,
      "couette: %s not drawn: this couette is built without rendering (COUETTE_BUILD_RENDER=OFF)\n",
      png.string().c_str());
}
#endif

} // namespace

int couette_converge(const ConvergeOptions& o) {
  CouetteOptions co;
  co.scene_path = o.scene_path;
  co.sets = o.sets;
  const Scene base = load_scene_with_overrides(co);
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
  const auto lists = parse_vary(o.vary);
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
  std::vector<Variant> vs = cross_product(base, lists);
  const fs::path out =
      o.out.empty() ? fs::path(base.str("output.dir")) / "converge" : fs::path(o.out);
  fs::create_directories(out);

  const bool tty = ::isatty(2) == 1;
  const double every = base.num("output.progress_every");
  const auto t_start = Clock::now();
  int code = kExitOk;
  for (std::size_t k = 0; k < vs.size(); ++k) {
    Variant& v = vs[k];
    char head[64];
    std::snprintf(head, sizeof head, "converge [%zu/%zu]", k + 1, vs.size());
    if (v.status != "ok") {
      if (!o.quiet) std::fprintf(stderr, "%s %s: %s\n", head, v.label().c_str(), v.status.c_str());
      continue;
    }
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
    }
    if (!o.quiet)
      std::fprintf(stderr,
                   "%s%s %s: %s, %.3g wall s, %.0f steps, %.3g particle-steps/s (%.0f s so far)\n",
                   tty ? "\r\033[K" : "", head, v.label().c_str(), v.status.c_str(), v.wall_s,
                   v.steps, v.particle_steps_per_s(), since(t_start));
  }

  std::size_t ref = vs.size();
  if (couette) {
    ref = choose_reference(vs);
    if (ref < vs.size()) {
      vs[ref].reference = true;
      for (auto& v : vs)
        if (v.ran && v.status == "ok" && !v.reference) errors_against(v, vs[ref]);
    }
  }
  // The cheapest variant none of whose errors is resolved.
  const Variant* cheapest = nullptr;
  for (const auto& v : vs) {
    if (!v.ran || v.status != "ok" || v.any_resolved() ||
        (couette && v.err.empty() && !v.reference))
      continue;
    if (!cheapest || v.step_cost(couette) < cheapest->step_cost(couette)) cheapest = &v;
  }

  write_text_atomic((out / "converge.csv").string(), csv(vs, keys));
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
  j["variants"] = json::array();
  for (const auto& v : vs) j["variants"].push_back(to_json(v));
  write_json(out / "converge.json", j);
  try {
    const std::string name = base.str("scene.name").empty() ? base.source : base.str("scene.name");
    const std::string against =
        couette ? "reference " + (ref < vs.size() ? vs[ref].label() : std::string("none"))
                : "closed forms";
    draw_png(out / "converge.png", vs, couette, name + ": error against cost (" + against + ")");
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "couette: converge.png not drawn: %s\n", e.what());
  }
  if (!o.quiet) {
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
