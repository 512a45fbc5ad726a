#pragma once
// Scene builders, written once and used by the app, the tests and the benchmarks.
#include <cstdint>
#include <random>

#include "sim/scene.hpp"
#include "sim/world.hpp"

namespace couette {

WorldConfig world_config(const Scene& scene);

// Diameters uniform in [d_min, d_max].
double random_diameter(std::mt19937_64& rng, double d_min, double d_max);

// n polydisperse grains on a jittered triangular lattice filling an Lx x Ly box at solid
// fraction phi (phi <= about 0.6 so that the lattice spacing clears the largest grain); random
// velocities of rms `speed` with zero total momentum, random spins of rms `spin`.
struct BoxSpec {
  std::size_t n = 400;
  double phi = 0.5, d_min = 0.8, d_max = 1.2, speed = 1.0, spin = 0.0;
  std::uint64_t seed = 1;
};
Grains box_grains(const BoxSpec&, double& Lx, double& Ly);
World build_box(const Scene&);

// A dense random packing: n polydisperse grains at rest in a periodic Lx x Ly box at solid
// fraction phi (up to about 0.84, frictionless random close packing of these disks).
// Deterministic from the seed. Grains are placed on the jittered lattice at phi_start, then the
// box and the positions are shrunk affinely in small increments, each followed by a few steps of
// frictionless, strongly damped dynamics that remove the overlaps the increment created; a last
// relaxation leaves overlaps of order 1e-3 d (kinetic energy removed). Costs ~ a few thousand
// steps: about a second for 15700 grains.
struct DenseSpec {
  std::size_t n = 1000;
  double phi = 0.82, d_min = 0.8, d_max = 1.2;
  std::uint64_t seed = 1;
  double phi_start = 0.6;    // lattice placement (must clear the largest grain)
  int melt_steps = 2000;     // nearly elastic gas at phi_start: forgets the lattice
  double strain_step = 2e-3; // linear shrink per increment
  int steps_per_increment = 20;
  int relax_steps = 4000; // at most, at the final density
  double p_final = 0.05;  // relaxed when the contact pressure is below this (P = 1 units)
};
Grains dense_box_grains(const DenseSpec&, double& Lx, double& Ly);
inline Grains dense_box_grains(std::size_t n, double phi, std::uint64_t seed, double& Lx,
                               double& Ly) {
  DenseSpec s;
  s.n = n;
  s.phi = phi;
  s.seed = seed;
  return dense_box_grains(s, Lx, Ly);
}

// Two grains about to collide head-on or obliquely (or a grain and a fixed wall grain).
struct Collision {
  double speed = 1, angle_deg = 0, spin = 0, d1 = 1, d2 = 1;
  bool wall_target = false;
};
Collision collision_spec(const Scene&);
World build_collision(const Scene&);
World build_collision(const Collision&, const WorldConfig&);

// What a collision run measures. Restitutions are of the relative velocity at the contact
// point; spin is the incoming grain's after the contact.
struct CollisionResult {
  bool separated = false;
  double restitution = 0;            // separation over approach normal speed
  double contact_duration = 0;       // from first to last step with an overlap
  double tangential_restitution = 0; // -vt_after / vt_before (contact point), 0 if vt_before = 0
  double rebound_spin = 0;
  double vt_after = 0;          // tangential velocity of the incoming grain's centre
  double max_ft_over_mu_fn = 0; // largest |Ft| / (mu Fn) seen (1 means sliding)
  std::uint64_t steps = 0;
};
// Steps the world until the two grains separate (or max_steps), measuring along the way.
CollisionResult run_collision(World&, std::uint64_t max_steps = 0);

} // namespace couette
