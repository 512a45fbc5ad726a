#pragma once
// The energy ledger (scene key run.energy_ledger): what the walls put into the grains, what the
// contacts dissipate, and what is stored, accumulated step by step by World when switched on.
// The residual, work in minus dissipated minus the change of stored energy, is zero for exact
// time integration; it measures the integrator's energy error (SPEC model, no drag).
namespace couette {

struct EnergyLedger {
  double work_inner = 0; // by the inner wall on the grains: -torque Omega dt
  double work_outer = 0; // by the outer wall on the grains: -radial force dRo/dt dt
  double work_body = 0;  // by a uniform body force (gravity), if any
  double pressure_work =
      0; // by the pressure on the outer wall: -P Theta Ro dRo/dt dt (the wall's own balance)
  double dissipated_normal =
      0; // normal dashpots (and the elastic energy the Fn >= 0 clip drops): (fn - kn h) dh/dt dt
  double dissipated_friction = 0; // sliding contacts: -ft vt dt minus the change of kt ut^2 / 2
  double stored0 = 0;             // kinetic + elastic energy when the ledger started
  double stored = 0;              // the same now (after the last step)

  double work_in() const { return work_inner + work_outer + work_body; }
  double dissipated() const { return dissipated_normal + dissipated_friction; }
  double stored_change() const { return stored - stored0; }
  double residual() const { return work_in() - dissipated() - stored_change(); }
};

} // namespace couette
