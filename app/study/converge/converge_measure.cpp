#include "app/study/converge/converge_variant.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "app/run/couette_commands.hpp"
#include "app/run/interrupt.hpp"
#include "sim/builders.hpp"
#include "sim/checkpoint.hpp"
#include "sim/protocol.hpp"

namespace couette::app::converge {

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
    check_interrupt(); // the variant is dropped and runs again, from its start, on a rerun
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

} // namespace couette::app::converge
