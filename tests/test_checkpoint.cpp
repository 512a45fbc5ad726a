// Checkpoints: a run that stops, saves, loads and continues is the same run, bit for bit; a
// file that is not a whole checkpoint of this version is refused with a reason.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "sim/annulus.hpp"
#include "sim/checkpoint.hpp"
#include "sim/protocol.hpp"

using namespace couette;
namespace fs = std::filesystem;

namespace {
// A small cell in a lively state: the deposit part-compressed, then friction on and the inner
// wall turning, so the state has wall motion, sliding and sticking contacts with history,
// seam pairs, and renumbering (sort every 3 rebuilds) within the compared window.
World lively_world(Integrator integ) {
  AnnulusSpec a;
  a.Ri = 10;
  a.sector = 0.25;
  a.n = 200;
  WorldConfig c;
  c.integrator = integ;
  c.sort_every = 3;
  World w = build_annulus(a, c);
  Preparation prep(w, PrepareParams{});
  prep.advance(12000);
  w.set_friction(0.4);
  w.walls_mut().Omega = 1.0 / a.Ri;
  w.walls_mut().pressure_control = true;
  w.run(3000);
  return w;
}

std::string temp_path(const std::string& name) {
  return (fs::temp_directory_path() / ("couette_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}
} // namespace

// N steps + save + load + N steps == 2N steps: every byte of the state, private neighbour
// state included (serialized forms compared), and the grain arrays compared exactly.
class CheckpointRoundTrip : public ::testing::TestWithParam<Integrator> {};

TEST_P(CheckpointRoundTrip, ContinuesBitForBit) {
  World a = lively_world(GetParam());
  const Checkpoint info{default_scene(), R"({"stage":"test"})"};
  const std::string path = temp_path("roundtrip.ckpt");
  CheckpointIO::save(a, info, path);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  Checkpoint back;
  World b = CheckpointIO::load(path, &back);
  EXPECT_EQ(back.meta, info.meta);
  EXPECT_EQ(CheckpointIO::serialize(a, info), CheckpointIO::serialize(b, info));
  const std::uint64_t rebuilds0 = a.rebuilds();
  a.run(2000);
  b.run(2000);
  EXPECT_GT(a.rebuilds(), rebuilds0 + 3) << "the window should include rebuilds and a renumbering";
  EXPECT_EQ(CheckpointIO::serialize(a, info), CheckpointIO::serialize(b, info));
  const Grains& ga = a.grains();
  const Grains& gb = b.grains();
  ASSERT_EQ(ga.size(), gb.size());
  EXPECT_EQ(0, std::memcmp(ga.x.data(), gb.x.data(), ga.size() * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(ga.vy.data(), gb.vy.data(), ga.size() * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(ga.wb.data(), gb.wb.data(), ga.size() * sizeof(double)));
  EXPECT_EQ(a.walls().Ro, b.walls().Ro);
  EXPECT_EQ(a.walls().inner_torque, b.walls().inner_torque);
  EXPECT_EQ(a.step_count(), b.step_count());
  EXPECT_EQ(a.time(), b.time());
  fs::remove(path);
}

INSTANTIATE_TEST_SUITE_P(BothIntegrators, CheckpointRoundTrip,
                         ::testing::Values(Integrator::Gear, Integrator::Verlet),
                         [](const auto& i) { return std::string(to_string(i.param)); });

// Scene values travel with the checkpoint.
TEST(Checkpoint, KeepsTheScene) {
  AnnulusSpec a;
  a.Ri = 8;
  a.n = 60;
  World w = build_annulus(a, WorldConfig{});
  Scene s = default_scene();
  s.set("drive.V_theta=0.25");
  s.set("cell.n=1400");
  Checkpoint back;
  World r =
      CheckpointIO::deserialize(CheckpointIO::serialize(w, Checkpoint{s, "{}"}), "mem", &back);
  EXPECT_EQ(back.scene.num("drive.V_theta"), 0.25);
  EXPECT_EQ(back.scene.integer("cell.n"), 1400);
  EXPECT_EQ(r.grains().size(), w.grains().size());
}

// Truncated at any length, one flipped byte, another version, or not a checkpoint at all:
// each refused with a one-line reason that names the file.
TEST(Checkpoint, RejectsTruncatedCorruptForeignAndOtherVersions) {
  AnnulusSpec a;
  a.Ri = 8;
  a.n = 60;
  World w = build_annulus(a, WorldConfig{});
  const std::string bytes = CheckpointIO::serialize(w, Checkpoint{default_scene(), "{}"});
  auto reason = [](const std::string& data) -> std::string {
    try {
      CheckpointIO::deserialize(data, "file.ckpt");
    } catch (const CheckpointError& e) { return e.what(); }
    return "accepted";
  };
  for (std::size_t len : {std::size_t{0}, std::size_t{5}, std::size_t{12}, std::size_t{24},
                          bytes.size() / 2, bytes.size() - 1}) {
    const std::string r = reason(bytes.substr(0, len));
    EXPECT_NE(r, "accepted") << "length " << len;
    EXPECT_EQ(r.find('\n'), std::string::npos);
    EXPECT_EQ(r.rfind("file.ckpt: ", 0), 0u) << r;
    if (len >= 24) { EXPECT_NE(r.find("truncated"), std::string::npos) << r; }
  }
  EXPECT_NE(reason("[scene]\ntype = \"couette\"\n").find("not a couette checkpoint"),
            std::string::npos);
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x40;
  EXPECT_NE(reason(flipped).find("checksum"), std::string::npos);
  std::string other = bytes;
  other[8] = static_cast<char>(kCheckpointVersion + 1);
  EXPECT_NE(reason(other).find("version"), std::string::npos);
  std::string longer = bytes + "x";
  EXPECT_NE(reason(longer), "accepted"); // trailing bytes: not the file that was written
  // Through the file system too.
  const std::string path = temp_path("trunc.ckpt");
  { std::ofstream(path, std::ios::binary) << bytes.substr(0, bytes.size() - 3); }
  EXPECT_THROW(CheckpointIO::load(path), CheckpointError);
  fs::remove(path);
  EXPECT_THROW(CheckpointIO::load(temp_path("does_not_exist.ckpt")), CheckpointError);
}

namespace {
// The file's FNV-1a checksum of its payload, as anyone who edits a checkpoint can recompute it:
// magic (8), version and byte order (4 + 4), payload length (8), payload, checksum (8).
void reseal(std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t k = 24; k < bytes.size() - 8; ++k) {
    h ^= static_cast<unsigned char>(bytes[k]);
    h *= 1099511628211ull;
  }
  std::memcpy(bytes.data() + bytes.size() - 8, &h, 8);
}

// Replaces the first double of `field` (found by its whole array's bytes) with `v`.
std::string with_value(std::string bytes, const std::vector<double>& field, std::size_t i,
                       double v) {
  const std::string whole(reinterpret_cast<const char*>(field.data()), field.size() * 8);
  const std::size_t at = bytes.find(whole);
  EXPECT_NE(at, std::string::npos);
  std::memcpy(bytes.data() + at + 8 * i, &v, 8);
  reseal(bytes);
  return bytes;
}
} // namespace

// Issue 20: a checkpoint whose bytes and checksum are sound but whose state no run can reach
// (edited by hand or written by another program) is refused on load with the reason, in one
// line; the unedited file with a recomputed checksum still loads (the edit is what is refused).
TEST(Checkpoint, RefusesAPhysicallyImpossibleState) {
  AnnulusSpec a;
  a.Ri = 8;
  a.n = 60;
  const World w = build_annulus(a, WorldConfig{});
  const Grains& g = w.grains();
  std::string bytes = CheckpointIO::serialize(w, Checkpoint{default_scene(), "{}"});
  std::string same = bytes;
  reseal(same);
  ASSERT_EQ(same, bytes) << "the test's checksum is the file's";
  const std::vector<double> material = {w.config().material.mu, w.config().material.e,
                                        w.config().material.kt_over_kn, w.config().material.kappa};
  const double far = 3 * w.walls().Ro;
  struct Case {
    const char* what;
    std::string bytes;
    const char* reason;
  };
  const Case cases[] = {
      {"negative mass", with_value(bytes, g.m, 0, -g.m[0]), "mass that is not positive"},
      {"zero mass", with_value(bytes, g.m, 3, 0.0), "mass that is not positive"},
      {"inverse mass not 1/m", with_value(bytes, g.inv_m, 0, 2 * g.inv_m[0]), "inverse mass"},
      {"outside the cell", with_value(bytes, g.x, 0, far), "outside the cell"},
      {"inside the inner wall", with_value(with_value(bytes, g.x, 1, 0.0), g.y, 1, 0.0),
       "outside the cell"},
      {"negative stiffness", with_value(bytes, material, 3, -1e4), "material.kappa"},
      {"restitution above 1", with_value(bytes, material, 1, 1.5), "material.e"},
      {"radius 0", with_value(bytes, g.r, 2, 0.0), "radius"},
      {"NaN velocity", with_value(bytes, g.vx, 4, std::nan("")), "not finite"},
  };
  for (const Case& c : cases) {
    std::string why = "accepted";
    try {
      CheckpointIO::deserialize(c.bytes, "file.ckpt");
    } catch (const CheckpointError& e) { why = e.what(); }
    EXPECT_NE(why.find(c.reason), std::string::npos) << c.what << ": " << why;
    EXPECT_EQ(why.rfind("file.ckpt: ", 0), 0u) << c.what << ": " << why;
    EXPECT_EQ(why.find('\n'), std::string::npos) << c.what;
  }
  EXPECT_NO_THROW(CheckpointIO::deserialize(same, "file.ckpt"));
}

// A checkpoint continues with another integrator or time step (couette converge, run --from):
// Gear -> Verlet drops the third derivatives, Verlet -> Gear starts them at zero, a new dt
// changes only the step. Checked against a world built with the target settings from the same
// positions and velocities: after the switch the continuation is that world's dynamics, not the
// old one's, and stays bounded (kinetic energy within a factor 2 of the unswitched run over a
// short window: a wrong dt or stale derivatives would blow up or freeze the flow).
TEST(Checkpoint, ContinuesWithAnotherIntegratorOrTimeStep) {
  const World gear = lively_world(Integrator::Gear);
  const Checkpoint info{default_scene(), "{}"};
  const std::string bytes = CheckpointIO::serialize(gear, info);
  {
    World same = CheckpointIO::deserialize(bytes, "same");
    CheckpointIO::change_stepping(same, Integrator::Gear, gear.config().dt_over_tc,
                                  gear.config().skin);
    EXPECT_EQ(CheckpointIO::serialize(same, info), bytes) << "no change asked: nothing changes";
  }
  World v = CheckpointIO::deserialize(bytes, "to_verlet");
  CheckpointIO::change_stepping(v, Integrator::Verlet, 0.01, gear.config().skin);
  EXPECT_EQ(v.config().integrator, Integrator::Verlet);
  EXPECT_DOUBLE_EQ(v.dt(), 0.01 * v.smallest_contact_time());
  for (std::size_t i = 0; i < v.grains().n_free; ++i) ASSERT_EQ(v.grains().bx[i], 0.0);
  // Back to Gear at a doubled dt, from the Verlet state.
  World g2 = CheckpointIO::deserialize(CheckpointIO::serialize(v, info), "to_gear");
  CheckpointIO::change_stepping(g2, Integrator::Gear, 0.04, 0.2);
  EXPECT_DOUBLE_EQ(g2.dt(), 0.04 * g2.smallest_contact_time());
  EXPECT_EQ(g2.config().skin, 0.2);
  World ref = CheckpointIO::deserialize(bytes, "ref");
  const double t_end = gear.time() + 400 * gear.dt();
  while (ref.time() < t_end) ref.step();
  while (v.time() < t_end) v.step();
  while (g2.time() < t_end) g2.step();
  EXPECT_NEAR(v.time(), t_end, v.dt());
  const double ke = ref.kinetic_energy();
  ASSERT_GT(ke, 0);
  for (const World* w : {&v, &g2}) {
    EXPECT_GT(w->kinetic_energy(), 0.5 * ke);
    EXPECT_LT(w->kinetic_energy(), 2.0 * ke);
    EXPECT_LT(w->max_overlap_seen(), 0.05);
  }
  // The Gear continuation has derivatives again (its corrector rebuilt them from zero).
  double b = 0;
  for (std::size_t i = 0; i < g2.grains().n_free; ++i) b += std::fabs(g2.grains().bx[i]);
  EXPECT_GT(b, 0);
}
