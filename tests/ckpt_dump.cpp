// couette_ckpt_dump FILE: a checkpoint's grains and contacts as JSON on stdout, so that a test
// in another language (tests/vtk_readback.py) can compare files against the saved state.
#include <cstdio>
#include <exception>

#include <nlohmann/json.hpp>

#include "sim/checkpoint.hpp"
#include "sim/contact_census.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: couette_ckpt_dump FILE\n");
    return 2;
  }
  try {
    const couette::World w = couette::CheckpointIO::load(argv[1]);
    const couette::Grains& g = w.grains();
    nlohmann::json j;
    j["time"] = w.time();
    j["step"] = w.step_count();
    j["n_free"] = g.n_free;
    j["x"] = g.x;
    j["y"] = g.y;
    j["r"] = g.r;
    j["vx"] = g.vx;
    j["vy"] = g.vy;
    j["spin"] = g.w;
    j["id"] = g.id;
    nlohmann::json kind = nlohmann::json::array(), contacts = nlohmann::json::array();
    for (auto k : g.kind) kind.push_back(static_cast<int>(k));
    for (const auto& p : w.pairs())
      // The contacts the snapshot and the profiles count (sim/contact_census.hpp).
      if (is_contact(p)) contacts.push_back({g.id[p.i], g.id[p.j], p.fn, p.ft, is_sliding(p)});
    j["kind"] = kind;
    j["contacts"] = contacts; // [id_i, id_j, fn, ft, sliding]
    std::printf("%s\n", j.dump().c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "couette_ckpt_dump: %s\n", e.what());
    return 2;
  }
}
