#include "app/run/cost_estimate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "app/run/couette_commands.hpp"
#include "sim/builders.hpp"
#include "sim/contact_law.hpp"

namespace couette::app {

namespace {

std::string g3(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2g", x);
  return b;
}

// Simulated time of the preparation: the wall's approach from its rest radius to the radius
// where the deposit reaches prepare.approach_fraction, then the settling under pressure control.
// The settling is measured, not derived: about 40 (window + damping time) in units of
// sqrt(m / P) (the small cells of the tests settle in 85, the default cell in about 100),
// and never more than prepare.max_time, where the preparation gives up.
double preparation_time(const Scene& s) {
  const double Ri = s.num("cell.Ri"), n = double(s.integer("cell.n"));
  const double dmin = s.num("grains.d_min"), dmax = s.num("grains.d_max");
  const double mean_area = std::numbers::pi / 4 * (dmin * dmin + dmin * dmax + dmax * dmax) / 3;
  const double half_theta = std::numbers::pi * s.num("cell.sector");
  const double Ro_a =
      std::sqrt(Ri * Ri + n * mean_area / (s.num("prepare.approach_fraction") * half_theta));
  const double Ro_start = std::max(s.num("cell.Ro_over_Ri") * Ri, Ro_a);
  const double approach = (Ro_start - Ro_a) / s.num("prepare.approach_speed");
  const double settle = 40 * (s.num("prepare.window") + s.num("prepare.damping_time")) /
                        std::sqrt(std::min(1.0, s.num("drive.P")));
  return std::min(approach + settle, s.num("prepare.max_time"));
}

// The key whose value makes `e` large, found by comparing with the same estimate of the
// defaults: the step (material.kappa through the contact time), the grains, or the time.
std::string key_to_change(const Scene& s, const CostEstimate& e, const CostEstimate& d) {
  const bool couette = s.type() == "couette";
  const double ratio_dt = d.dt / e.dt;
  const double grains = e.stages.empty() ? 0 : e.stages[0].grains;
  const double ratio_n = grains / std::max(1.0, d.stages.empty() ? 1.0 : d.stages[0].grains);
  const double ratio_t = (e.steps() * e.dt) / std::max(1e-300, d.steps() * d.dt);
  const std::string n_key = couette ? "cell.n" : "grains.n";
  if (ratio_dt >= ratio_n && ratio_dt >= ratio_t)
    return "material.kappa (" + g3(s.num("material.kappa")) +
           ": its contact time sets dt = " + g3(e.dt) + ")";
  if (ratio_n >= ratio_t) return n_key + " (" + g3(grains) + " grains)";
  if (!couette || s.integer("run.steps") > 0 || s.num("run.time") > 0)
    return s.integer("run.steps") > 0 ? "run.steps" : "run.time";
  return "drive.P, drive.V_theta or steady.*_travel (P = " + g3(s.num("drive.P")) +
         ", V_theta = " + g3(s.num("drive.V_theta")) + ")";
}

} // namespace

double CostEstimate::steps() const {
  double n = 0;
  for (const auto& s : stages) n += s.steps;
  return n;
}

double CostEstimate::particle_steps() const {
  double n = 0;
  for (const auto& s : stages) n += s.steps * s.grains;
  return n;
}

std::string CostEstimate::describe() const {
  std::string s = "about " + g3(particle_steps()) + " particle-steps (";
  for (std::size_t k = 0; k < stages.size(); ++k)
    s += (k ? ", " : "") + stages[k].name + " " + g3(stages[k].steps) + " steps";
  if (!stages.empty()) s += ", " + g3(stages[0].grains) + " grains";
  return s + ", dt " + g3(dt) + ")";
}

double estimated_dt(const Scene& s, bool preparation) {
  const Material m = s.material();
  const double dmin = s.type() == "collision"
                          ? std::min(s.num("collision.d1"), s.num("collision.d2"))
                          : s.num("grains.d_min");
  // The two lightest grains (mass d^2) set the contact time, as World::stiffest_reduced_mass.
  const double tc = contact_time(m.kn(), dmin * dmin / 2, m.e);
  const double own = preparation ? s.num("prepare.dt_over_tc") : 0.0;
  return (own > 0 ? own : s.num("run.dt_over_tc")) * tc;
}

CostEstimate estimate_couette(const Scene& s, bool prepare, bool shear, double fixed_steps,
                              int runs) {
  CostEstimate e;
  const double n = double(s.integer("cell.n"));
  e.dt = estimated_dt(s);
  if (prepare) e.stages.push_back({"preparation", preparation_time(s) / estimated_dt(s, true), n});
  if (shear) {
    const double V = std::max(1e-300, std::fabs(s.num("drive.V_theta")));
    const double steps =
        fixed_steps > 0
            ? fixed_steps
            : (s.num("steady.transient_travel") + s.num("steady.measure_travel")) / V / e.dt;
    e.stages.push_back(
        {runs > 1 ? "shear " + std::to_string(runs) + " x" : "shear", steps * runs, n});
  }
  // The same estimate of the default cell, for the advice.
  const Scene d = default_scene();
  CostEstimate def;
  def.dt = estimated_dt(d);
  def.stages.push_back(
      {"", preparation_time(d) / estimated_dt(d, true), double(d.integer("cell.n"))});
  def.stages.push_back({"", 300 / def.dt, double(d.integer("cell.n"))});
  e.key_to_change = key_to_change(s, e, def);
  return e;
}

CostEstimate estimate_steps(const Scene& s, double steps) {
  CostEstimate e;
  e.dt = estimated_dt(s);
  e.stages.push_back({"run", steps, s.type() == "collision" ? 2.0 : double(s.integer("grains.n"))});
  Scene d = default_scene();
  d.set_value("scene.type", std::string("box"));
  CostEstimate def; // the default box: 1000 steps
  def.dt = estimated_dt(d);
  def.stages.push_back({"run", 1000, double(d.integer("grains.n"))});
  e.key_to_change = key_to_change(s, e, def);
  return e;
}

double measured_rate() {
  Scene s = default_scene();
  s.set_value("scene.type", std::string("box"));
  s.set_value("run.threads", 1LL);
  World w = build_box(s);
  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t steps = 0;
  double el = 0;
  while ((el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()) <
         0.03) {
    w.run(50);
    steps += 50;
  }
  return el > 0 ? double(steps) * double(w.grains().n_free) / el : 0;
}

std::string check_cost(const CostEstimate& e, bool force, bool quiet) {
  const double ps = e.particle_steps();
  const bool absurd = !(ps <= kAbsurdParticleSteps);
  if (absurd && !force)
    throw SceneError(e.what + ": " + e.describe() + ", past the " + g3(kAbsurdParticleSteps) +
                     " this refuses (weeks of computing); change " +
                     (e.key_to_change.empty() ? "the scene" : e.key_to_change) +
                     ", or add --force to run it anyway");
  if (quiet) return "";
  const double rate = measured_rate();
  return "couette: " + e.what + ": " + e.describe() + ", ~" + hms(rate > 0 ? ps / rate : NAN) +
         " on this machine at " + g3(rate) + " particle-steps/s" + (absurd ? " (--force)" : "");
}

} // namespace couette::app
