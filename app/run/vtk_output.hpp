#pragma once
// ParaView output of a run: VTK XML PolyData (.vtp, ASCII) written from snapshots, so it needs
// no GL and works in the core-only build. One frame is two files, a collection ties them to
// the simulated time:
//   DIR/vtk/grains_000000.vtp    grains as points: radius, velocity, spin, kind, id, contacts,
//                                sliding_share (point data; the verts make them visible)
//   DIR/vtk/contacts_000000.vtp  contacts as lines between the two centres as the force law
//                                saw them: fn, ft, mobilised, sliding, grain_i, grain_j (ids)
//   DIR/couette.pvd              both series with their times (part 0 grains, part 1 contacts),
//                                rewritten after every frame, so a stopped run leaves it valid
//   DIR/profiles.vtp, DIR/profiles_fine.vtp  the radial profiles of profiles*.csv as a line
//                                along x = r (point data: every column of the CSV)
// Each file carries TimeValue, step and wall_travel as field data. Values are the snapshot's
// (float32 for grain and contact fields).
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "sim/snapshot.hpp"

namespace couette::app {

std::string grains_vtp(const Snapshot& s);
std::string contacts_vtp(const Snapshot& s);
std::string profiles_vtp(const SnapshotProfiles& p);

class VtkSeries {
public:
  explicit VtkSeries(std::filesystem::path out_dir); // creates DIR/vtk
  void add(const Snapshot& s);                       // one frame, then the .pvd
  int frames() const { return static_cast<int>(times_.size()); }
  // profiles.vtp and profiles_fine.vtp from DIR/profiles*.csv, where those exist; returns how
  // many it wrote.
  int write_profiles() const;

private:
  std::filesystem::path out_, dir_;
  std::vector<double> times_;
};

} // namespace couette::app
