#pragma once
// What the simulation publishes for anyone who only looks (renderer, plots, movie writer).
// Plain data, copied out under a short lock: nothing here points back into the live World.
#include <cstdint>
#include <string>
#include <vector>

namespace couette {

// The one test of "this sector is the whole ring" (sector = Theta / 2 pi, in (0, 1]): within
// round-off of 1. The simulation (no seam) and the drawing (no sector edges) both use it.
constexpr bool is_full_ring(double sector) { return sector >= 1.0 - 1e-9; }

enum class GrainKind : std::uint8_t { Free = 0, InnerWall = 1, OuterWall = 2 };

struct SnapshotContact {
  // End points are the two centres as the force law saw them (the partner across a periodic
  // seam is given at its image position), so a renderer draws a segment without knowing the
  // domain.
  float x0, y0, x1, y1;
  float fn;        // normal force magnitude (>= 0)
  float ft;        // signed tangential force along t
  float mobilised; // |ft| / (mu fn), in [0, 1]; 0 when mu fn == 0
  std::uint32_t i, j;
  bool sliding;
};

// One radial profile column set, as written to profiles.csv (name -> values per bin).
struct SnapshotProfiles {
  std::vector<std::string> names;           // column names, first is "r"
  std::vector<std::vector<double>> columns; // columns[k][bin]
  int samples = 0;
  const std::vector<double>* column(const std::string& name) const {
    for (std::size_t k = 0; k < names.size(); ++k)
      if (names[k] == name) return &columns[k];
    return nullptr;
  }
};

struct Snapshot {
  // grains
  std::vector<float> x, y, r, vx, vy, spin;
  std::vector<GrainKind> kind;
  std::vector<float> sliding_fraction; // per grain: sliding contacts / contacts (0 if none)
  // contacts
  std::vector<SnapshotContact> contacts;
  // cell geometry (zeros for scenes without an annular cell)
  double Ri = 0, Ro = 0, sector = 1; // sector = Theta / (2 pi)
  double V_theta = 0, P = 0, mu = 0;
  bool annular = false;
  // domain box for non-annular scenes: [xmin, xmax] x [ymin, ymax]
  double xmin = 0, xmax = 0, ymin = 0, ymax = 0;
  // clock and rates
  double time = 0, wall_travel = 0;
  std::uint64_t step = 0;
  double steps_per_second = 0, particle_steps_per_second = 0;
  double S = 0; // inner-wall shear stress from the torque (running average)
  double steady_progress = 0; // 0..1 of transient + measurement
  std::string phase; // "paused", "transient", "measuring", ...
  std::string status = "ok";
  std::string note;  // a line from the protocol for the UI (e.g. where the prepared state came from)
  // running radial profiles (smoothed and fine), and the reference relations on the same r
  SnapshotProfiles profiles, profiles_fine, reference;
};

} // namespace couette
