// Starting where the physics is (app/run/steady_start, ShearParams::travel_before): a steady state
// is used only when it matches the scene and is past the transient; its wall travel at the
// drive counts towards the SPEC's transient, and the averages say whether they are steady.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "app/run/cell_outputs.hpp"
#include "app/run/steady_start.hpp"
#include "sim/annulus.hpp"
#include "sim/checkpoint.hpp"
#include "sim/protocol.hpp"
#include "steady_fixture.hpp"
#include "test_util.hpp"

using namespace couette;
namespace fs = std::filesystem;
using couette::testing::small_cell;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("couette_steady_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

ShearParams params(double transient, double before, std::uint64_t fixed = 0) {
  ShearParams p;
  p.V_theta = 1;
  p.transient_travel = transient;
  p.measure_travel = 1;
  p.samples = 2;
  p.fixed_steps = fixed;
  p.travel_before = before;
  return p;
}

} // namespace

TEST(SteadyStart, TravelAtTheDriveShortensTheTransientAndMakesAveragesSteady) {
  World w = build_annulus(small_cell());
  const double dt = w.dt();
  {
    World a = w;
    ShearRun fresh(a, params(0.1, 0));
    fresh.advance(1);
    EXPECT_FALSE(fresh.averages_steady()) << "inside the transient";
  }
  {
    World a = w;
    ShearRun done(a, params(0.1, 0.1)); // the whole transient already done at this drive
    EXPECT_STREQ(done.phase(), "measuring");
    EXPECT_FALSE(done.averages_steady()) << "no step of averages yet";
    done.advance(1);
    EXPECT_TRUE(done.averages_steady());
    EXPECT_NEAR(done.travel_since_change(), 0.1 + dt, 1e-9);
  }
  {
    World a = w;
    ShearRun part(a, params(0.1, 0.04, 50)); // fixed steps average from the start: too early
    part.advance(1);
    EXPECT_FALSE(part.averages_steady());
  }
}

TEST(SteadyStart, MetadataCountsTravelOnlyAtTheSameDrive) {
  const Scene s = small_cell();
  Checkpoint ck{s, app::shear_meta(s.num("drive.V_theta"), s.num("drive.P"), 123.5)};
  EXPECT_EQ(app::travel_at_drive(ck, s), 123.5);
  Scene other = s;
  other.set("drive.V_theta=0.25");
  EXPECT_EQ(app::travel_at_drive(ck, other), 0.0) << "another V_theta starts a new transient";
  other = s;
  other.set("drive.P=2");
  EXPECT_EQ(app::travel_at_drive(ck, other), 0.0);
  EXPECT_EQ(app::travel_at_drive(Checkpoint{s, R"({"stage":"prepared"})"}, s), 0.0);
  EXPECT_EQ(app::travel_at_drive(Checkpoint{s, R"({"stage":"shear","V_theta":1})"}, s), 0.0)
      << "older metadata";
  EXPECT_EQ(app::travel_at_drive(Checkpoint{s, "not json"}, s), 0.0);
}

TEST(SteadyStart, OnlyAMatchingStatePastTheTransientIsUsed) {
  const fs::path d = scratch("match");
  const Scene s = small_cell();
  const World w = build_annulus(s);
  const double V = s.num("drive.V_theta"), P = s.num("drive.P");
  CheckpointIO::save(w, Checkpoint{s, app::shear_meta(V, P, 150)}, (d / "good.ckpt").string());
  std::string why;
  auto st = app::load_steady(s, d / "good.ckpt", &why);
  ASSERT_TRUE(st) << why;
  EXPECT_EQ(st->travel, 150);

  Scene faster = s;
  faster.set("drive.V_theta=2.5");
  EXPECT_FALSE(app::load_steady(faster, d / "good.ckpt", &why));
  EXPECT_NE(why.find("drive.V_theta"), std::string::npos) << why;
  Scene bigger = s;
  bigger.set("cell.n=121");
  EXPECT_FALSE(app::load_steady(bigger, d / "good.ckpt", &why));
  EXPECT_NE(why.find("cell.n"), std::string::npos) << why;

  CheckpointIO::save(w, Checkpoint{s, app::shear_meta(V, P, 50)}, (d / "young.ckpt").string());
  EXPECT_FALSE(app::load_steady(s, d / "young.ckpt", &why));
  EXPECT_NE(why.find("transient"), std::string::npos) << why;

  // Another checkpoint version: the version field follows the magic; bump it.
  std::string bytes = CheckpointIO::serialize(w, Checkpoint{s, app::shear_meta(V, P, 150)});
  const std::size_t at = 8; // after the 8-byte magic (sim/checkpoint.cpp)
  std::uint32_t v;
  std::memcpy(&v, bytes.data() + at, sizeof v);
  ASSERT_EQ(v, kCheckpointVersion) << "the header layout changed: update this test";
  v += 1;
  std::memcpy(bytes.data() + at, &v, sizeof v);
  std::ofstream((d / "old.ckpt").string(), std::ios::binary) << bytes;
  EXPECT_FALSE(app::load_steady(s, d / "old.ckpt", &why));
  EXPECT_NE(why.find("version"), std::string::npos) << why;
  EXPECT_FALSE(app::load_steady(s, d / "absent.ckpt", &why));

  // find_steady: the shipped file first, then the cache; the note says which and why.
  std::string note;
  fs::create_directories(d / "cache");
  fs::copy_file(d / "good.ckpt", app::steady_cache_path(s, d / "cache"));
  auto f = app::find_steady(s, d / "old.ckpt", d / "cache", &note);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->file, app::steady_cache_path(s, d / "cache"));
  EXPECT_NE(note.find("version"), std::string::npos) << note;
  fs::remove_all(d);
}

// summary.json gives its stresses in units of P (SPEC "Units"), as the window does, and S also
// in the simulation's units: at P = 10 the two differ by 10.
TEST(SteadyStart, SummaryStressesAreInUnitsOfP) {
  // A sheared state (a fresh deposit has no contacts, so no torque yet), its pressure set to
  // 10 for the run: the walls carry P into the summary.
  auto shipped = couette::testing::shipped_R25_steady();
  ASSERT_TRUE(shipped.state) << shipped.why;
  World& w = shipped.state->world;
  w.walls_mut().P = 10;
  ShearRun run(w, params(0.0, 0, 40));
  run.advance(40);
  ASSERT_GT(run.profiles().samples(), 0);
  const fs::path d = scratch("units");
  const nlohmann::json j = app::write_shear_outputs(d, run, w);
  EXPECT_EQ(j["P"].get<double>(), 10.0);
  ASSERT_NE(run.S_mean(), 0.0);
  EXPECT_EQ(j["S_sim_units"].get<double>(), run.S_mean());
  EXPECT_DOUBLE_EQ(j["S"].get<double>(), run.S_mean() / 10);
  fs::remove_all(d);
}
