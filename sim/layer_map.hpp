#pragma once
// Seeing the wall's structure: what accumulates over time near the inner wall, in the frame
// co-rotating with it (the wall grains then stand still, so the layers' registry with their
// bumps shows). GL-free; each fills its part of a Snapshot.
//  - LayerMap: time-averaged density of grain centres, arc length Ri (theta - wall angle) by
//    r - Ri over the first layers.
//  - WallSlip: the first layer's mean v_theta / V_theta and mean spin against the wall's Omega.
//  - Trails: the recent paths of the grains of the first layers.
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "sim/snapshot.hpp"
#include "sim/world.hpp"

namespace couette {

struct LayerMapOptions {
  double depth = 8; // r - Ri up to this (units of d)
  double below = 1; // and down to -below: the wall grains' centres (their bumps) show too
  double dr = 0.05; // radial bin: layers are ~0.9 d apart, their width a few tenths
  double ds = 0.2;  // arc bin at Ri (the wall's bumps are about 1 d wide)
};

class LayerMap {
public:
  explicit LayerMap(const World& w, LayerMapOptions opt = {});
  // Counts the centres of every grain (wall grains included) in the co-rotating frame.
  void sample(const World& w);
  void clear();
  long long samples() const { return samples_; }
  SnapshotLayerMap snapshot() const; // density per unit area and sample
  // CSV: "s,r_minus_Ri,density" one row per bin (s = arc length at Ri from the wall's origin).
  std::string to_csv() const;

private:
  friend struct RunStateIO; // --resume: saves and restores the counts
  LayerMapOptions opt_;
  double Ri_ = 0, Theta_ = 0, s_max_ = 0;
  int n_s_ = 0, n_r_ = 0;
  std::vector<std::uint32_t> count_;
  long long samples_ = 0;
};

// Running means over samples of the first layer (layer_index 1, flowing grains only).
class WallSlip {
public:
  void sample(const World& w);
  void clear() { *this = WallSlip{}; }
  long long samples() const { return n_; }
  double v_ratio() const; // <v_theta> / V_theta of the first layer (1: no slip)
  double spin() const;    // <omega> of the first layer
  double wall_spin() const { return Omega_; }
  void fill(Snapshot& s) const;

private:
  friend struct RunStateIO; // --resume: saves and restores the running sums bit for bit
  double v_sum_ = 0, spin_sum_ = 0, Omega_ = 0, V_ = 0;
  long long n_ = 0;
};

// Positions of the grains of the first `layers` layers in the co-rotating frame, kept over the
// last `travel` of wall travel; fill() draws them at the wall's present angle.
class Trails {
public:
  explicit Trails(int layers = 3, double travel = 3, double every = 0.05)
      : layers_(layers), travel_(travel), every_(every) {}
  // Records a sample when the wall moved `every` since the last one.
  void after_step(const World& w);
  void clear() { samples_.clear(); }
  void fill(Snapshot& s, const World& w) const;

private:
  struct Point {
    std::uint32_t id;
    std::uint8_t layer;
    float s, r;
  };
  struct Sample {
    double travel;
    std::vector<Point> points;
  };
  int layers_;
  double travel_, every_;
  double last_ = -1e300;
  std::deque<Sample> samples_;
};

} // namespace couette
