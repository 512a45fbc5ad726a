// The `couette` command and scene validation: every rejected input is one line naming the file,
// the key and the reason, with exit code 2; a blow-up is exit code 3 with its status written; and
// the "done when" check: the collision scene's measured restitution matches the clipped
// law within 1 % at dt = tc / 5000, for both integrators, e = 0.1 and 0.9.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "sim/contact_law.hpp"
#include "sim/scene.hpp"

using namespace couette;
using namespace couette_test;

namespace {

std::string write_scene(const fs::path& dir, const std::string& name, const std::string& text) {
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}

struct BadCase {
  const char* name;
  const char* toml;
  const char* key;    // must appear in the message
  const char* reason; // must appear in the message
};

const BadCase kBad[] = {
    {"unknown_key", "[material]\nmu = 0.4\nstiffnes = 3\n", "material.stiffnes", "unknown key"},
    {"unknown_section", "[materials]\nmu = 0.4\n", "materials.mu", "unknown key"},
    {"wrong_type", "[material]\nmu = \"high\"\n", "material.mu", "expected a number"},
    {"wrong_type_int", "[grains]\nn = 2.5\n", "grains.n", "expected an integer"},
    {"negative_stiffness", "[material]\nkappa = -1e4\n", "material.kappa",
     "must be in [10, 1e+12]"},
    {"negative_kt", "[material]\nkt_over_kn = -0.5\n", "material.kt_over_kn", "must be in [0, 10]"},
    {"e_zero", "[material]\ne = 0.0\n", "material.e", "must be in (0, 1]"},
    {"e_above_one", "[material]\ne = 1.5\n", "material.e", "must be in (0, 1]"},
    {"mu_negative", "[material]\nmu = -0.1\n", "material.mu", "must be in [0, 100]"},
    {"dt_above_gear_limit", "[run]\nintegrator = \"gear\"\ndt_over_tc = 0.2\n", "run.dt_over_tc",
     "stability limit"},
    {"dt_above_verlet_limit", "[run]\nintegrator = \"verlet\"\ndt_over_tc = 0.3\n",
     "run.dt_over_tc", "stability limit"},
    {"malformed", "[material\nmu = 0.4\n", "malformed TOML", ":1:"},
    {"top_level_key", "mu = 0.4\n", "'mu'", "must be a [section]"},
};

// parse_scene: the message is "SOURCE: section.key: reason" (one line).
TEST(BadInput, ParseSceneNamesFileKeyAndReason) {
  for (const auto& c : kBad) {
    try {
      parse_scene(c.toml, "bad.toml");
      ADD_FAILURE() << c.name << ": accepted";
    } catch (const SceneError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind("bad.toml", 0), 0u) << c.name << ": " << m;
      EXPECT_NE(m.find(c.key), std::string::npos) << c.name << ": " << m;
      EXPECT_NE(m.find(c.reason), std::string::npos) << c.name << ": " << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << c.name << ": " << m;
    }
  }
}

// The same cases through the binary: exit code 2 and the one line on stderr.
TEST(BadInput, CommandExitsWithCode2AndOneLine) {
  const fs::path dir = scratch("couette_cli_");
  for (const auto& c : kBad) {
    const std::string file = write_scene(dir, std::string(c.name) + ".toml", c.toml);
    const auto r = run_couette("run " + q(file) + " --out " + q((dir / "out").string()));
    EXPECT_EQ(r.code, 2) << c.name << ": " << r.out;
    EXPECT_NE(r.out.find(file), std::string::npos) << c.name << ": " << r.out;
    EXPECT_NE(r.out.find(c.key), std::string::npos) << c.name << ": " << r.out;
    EXPECT_NE(r.out.find(c.reason), std::string::npos) << c.name << ": " << r.out;
    EXPECT_EQ(lines(r.out), 1) << c.name << ": " << r.out;
  }
  fs::remove_all(dir);
}

// --set goes through the same gate.
TEST(BadInput, SetOverridesAreValidatedToo) {
  const fs::path dir = scratch("couette_cli_");
  const std::string scene = std::string(COUETTE_SOURCE_DIR) + "/assets/scenes/collision.toml";
  struct S {
    const char* set;
    const char* expect;
  };
  for (const S s :
       {S{"material.e=1.5", "material.e"}, S{"material.mu=-1", "material.mu"},
        S{"material.kappa=-3", "material.kappa"}, S{"nosuch.key=1", "unknown key"},
        S{"material.mu=abc", "expected a number"}, S{"run.dt_over_tc=0.5", "stability limit"},
        S{"run.integrator=euler", "run.integrator"},
        S{"material.e", "expected section.key=value"}}) {
    const auto r = run_couette("run " + q(scene) + " --set " + q(s.set) + " --out " +
                               q((dir / "out").string()));
    EXPECT_EQ(r.code, 2) << s.set << ": " << r.out;
    EXPECT_NE(r.out.find(s.expect), std::string::npos) << s.set << ": " << r.out;
    EXPECT_EQ(lines(r.out), 1) << s.set << ": " << r.out;
  }
  const auto missing = run_couette("run " + q((dir / "nope.toml").string()));
  EXPECT_EQ(missing.code, 2) << missing.out;
  EXPECT_NE(missing.out.find("cannot open"), std::string::npos) << missing.out;
  const auto badflag = run_couette("run " + q(scene) + " --no-such-flag");
  EXPECT_EQ(badflag.code, 2) << badflag.out;
  fs::remove_all(dir);
}

// A run that blows up (an overlap threshold the impact must exceed) exits with code 3, says so
// on one line naming step and grains, and still writes summary.json with the error as status.
TEST(BadInput, BlowUpExitsWithCode3AndWritesTheSummary) {
  const fs::path dir = scratch("couette_cli_");
  const std::string scene = std::string(COUETTE_SOURCE_DIR) + "/assets/scenes/collision.toml";
  const auto r =
      run_couette("run " + q(scene) + " --set run.max_overlap=0.001 --out " + q(dir.string()));
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("blow-up at step"), std::string::npos) << r.out;
  std::ifstream in(dir / "summary.json");
  ASSERT_TRUE(in) << "no summary.json after a blow-up";
  const auto j = nlohmann::json::parse(in);
  EXPECT_NE(j.at("status").get<std::string>().find("blow-up"), std::string::npos);
  EXPECT_GT(j.at("steps").get<long long>(), 0);
  EXPECT_TRUE(j.contains("blow_up"));
  fs::remove_all(dir);
}

// The acceptance check. 1 %: the SPEC's requirement; at dt/tc = 2e-4 the first-order
// error of either scheme is ~1e-3 relative (test_integrators), ten times less.
TEST(DoneWhen, CollisionSummaryRestitutionMatchesClippedLaw) {
  const fs::path dir = scratch("couette_cli_");
  const std::string scene = std::string(COUETTE_SOURCE_DIR) + "/assets/scenes/collision.toml";
  for (const char* integ : {"gear", "verlet"})
    for (double e : {0.1, 0.9}) {
      const fs::path out = dir / (std::string(integ) + std::to_string(e));
      const auto r = run_couette("run " + q(scene) + " --set material.e=" + std::to_string(e) +
                                 " --set run.dt_over_tc=0.0002 --set run.integrator=" + integ +
                                 " --out " + q(out.string()) + " --quiet");
      ASSERT_EQ(r.code, 0) << r.out;
      std::ifstream in(out / "summary.json");
      ASSERT_TRUE(in);
      const auto j = nlohmann::json::parse(in);
      for (const char* k : {"n_grains", "steps", "sim_time", "dt", "integrator", "wall_seconds",
                            "particle_steps_per_second", "max_overlap", "status", "restitution",
                            "contact_duration"})
        EXPECT_TRUE(j.contains(k)) << "summary.json lacks " << k;
      EXPECT_EQ(j.at("status"), "ok");
      EXPECT_EQ(j.at("integrator"), integ);
      const double expected = clipped_restitution(e), got = j.at("restitution").get<double>();
      EXPECT_NEAR(got, expected, 0.01 * expected) << integ << " e=" << e;
      std::printf("%s e=%.1f: restitution %.6f, clipped law %.6f (%.1e relative)\n", integ, e, got,
                  expected, got / expected - 1);
    }
  fs::remove_all(dir);
}

// An oblique impact's summary carries the tangential figures (values checked in test_oblique).
TEST(DoneWhen, ObliqueCollisionSummaryHasTangentialFigures) {
  const fs::path dir = scratch("couette_cli_");
  const std::string scene = std::string(COUETTE_SOURCE_DIR) + "/assets/scenes/collision.toml";
  const auto r = run_couette("run " + q(scene) + " --set collision.angle=40 --out " +
                             q(dir.string()) + " --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(dir / "summary.json");
  const auto j = nlohmann::json::parse(in);
  for (const char* k : {"tangential_restitution", "rebound_spin", "max_ft_over_mu_fn"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_LE(j.at("max_ft_over_mu_fn").get<double>(), 1 + 1e-12);
  EXPECT_LT(j.at("rebound_spin").get<double>(), 0); // friction spins the grain against its slide
  fs::remove_all(dir);
}

} // namespace

// ---- frames and movies of `couette run` (offscreen) -------------------------------------------
#if COUETTE_HAVE_RENDER

namespace {
// Width and height from a PNG's IHDR chunk (bytes 16..23, big-endian), 0x0 if not a PNG.
std::pair<int, int> png_size(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  unsigned char b[24] = {};
  in.read(reinterpret_cast<char*>(b), 24);
  if (!in || b[1] != 'P' || b[2] != 'N' || b[3] != 'G') return {0, 0};
  auto be = [&](int k) {
    return int(b[k]) << 24 | int(b[k + 1]) << 16 | int(b[k + 2]) << 8 | int(b[k + 3]);
  };
  return {be(16), be(20)};
}
fs::path frame(const fs::path& dir, int k) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06d.png", k);
  return dir / "frames" / name;
}
} // namespace

TEST(Frames, BoxRunDrawsAFrameEveryNStepsAtTheGivenSize) {
  const fs::path d = scratch("couette_cli_");
  const std::string scene =
      write_scene(d, "box.toml", "[scene]\ntype = \"box\"\n[grains]\nn = 60\n[run]\nsteps = 100\n");
  const auto r =
      run_couette("run " + q(scene) +
                  " --frames 25 --size 160x120 --colouring spin --quiet --out " + q(d.string()));
  ASSERT_EQ(r.code, 0) << r.out;
  for (int k = 0; k <= 4; ++k)
    EXPECT_EQ(png_size(frame(d, k)), std::make_pair(160, 120)) << k; // the start + 4
  EXPECT_FALSE(fs::exists(frame(d, 5)));
  EXPECT_TRUE(fs::exists(d / "summary.json"));
}

TEST(Frames, CollisionFramesReplayTheMeasuredRun) {
  const fs::path d = scratch("couette_cli_");
  const auto r =
      run_couette("run " + q(std::string(COUETTE_SOURCE_DIR) + "/assets/scenes/collision.toml") +
                  " --frames 20 --size 64x48 --quiet --out " + q(d.string()));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(png_size(frame(d, 0)), std::make_pair(64, 48));
  EXPECT_TRUE(fs::exists(frame(d, 1)));
}

TEST(Frames, CouetteMovieHasOneFramePerIntervalAndTheStart) {
  if (std::system("command -v ffprobe > /dev/null 2>&1") != 0) GTEST_SKIP() << "no ffprobe";
  const fs::path d = scratch("couette_cli_");
  // A small cell (seconds to prepare), 400 steps of shear, a frame every 100: 5 frames.
  const auto r = run_couette(
      "run " + q(std::string(COUETTE_SOURCE_DIR) + "/assets/scenes/couette_R25.toml") +
      " --set cell.Ri=8 --set cell.n=120 --steps 400 --frames 100 --movie " +
      q((d / "m.mp4").string()) + " --plots --size 320x180 --quiet --out " + q(d.string()));
  ASSERT_EQ(r.code, 0) << r.out;
  FILE* f = ::popen(("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                     "stream=nb_read_frames,width,height -of csv=p=0 " +
                     q((d / "m.mp4").string()))
                        .c_str(),
                    "r");
  ASSERT_NE(f, nullptr);
  char buf[256] = {};
  const bool got = std::fgets(buf, sizeof buf, f) != nullptr;
  ::pclose(f);
  ASSERT_TRUE(got);
  EXPECT_EQ(std::string(buf), "320,180,5\n");
  EXPECT_EQ(png_size(frame(d, 4)), std::make_pair(320, 180));
  EXPECT_TRUE(fs::exists(d / "profiles.csv"));
}

TEST(Frames, MissingFfmpegStopsTheRunBeforeItStarts) {
  const fs::path d = scratch("couette_cli_");
  // Through the environment, as a machine without ffmpeg would be.
  const auto r =
      run_couette("run " + q(std::string(COUETTE_SOURCE_DIR) + "/assets/scenes/collision.toml") +
                      " --movie " + q((d / "m2.mp4").string()) + " --out " + q((d / "o2").string()),
                  "COUETTE_FFMPEG=/nonexistent/ffmpeg");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("ffmpeg"), std::string::npos) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_FALSE(fs::exists(d / "o2" / "summary.json")); // nothing ran
}

TEST(Frames, BadFrameOptionsExitWithCode2) {
  const fs::path d = scratch("couette_cli_");
  const std::string scene = q(std::string(COUETTE_SOURCE_DIR) + "/assets/scenes/collision.toml");
  const auto a = run_couette("run " + scene + " --frames 10 --size 12x5 --out " + q(d.string()));
  EXPECT_EQ(a.code, 2) << a.out;
  EXPECT_NE(a.out.find("--size"), std::string::npos) << a.out;
  const auto b =
      run_couette("run " + scene + " --frames 10 --colouring rainbow --out " + q(d.string()));
  EXPECT_EQ(b.code, 2) << b.out;
  EXPECT_NE(b.out.find("--colouring"), std::string::npos) << b.out;
}
#else
// The core-only build (COUETTE_BUILD_RENDER=OFF) refuses frames before anything runs.
TEST(Frames, CoreOnlyBuildRefusesFramesWithCode2) {
  const fs::path d = scratch("couette_cli_");
  const std::string scene = q(std::string(COUETTE_SOURCE_DIR) + "/assets/scenes/collision.toml");
  for (const char* opt : {" --frames 10", " --movie m.mp4"}) {
    const auto r = run_couette("run " + scene + opt + " --out " + q(d.string()));
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("COUETTE_BUILD_RENDER"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(d / "summary.json")); // nothing ran
  }
  const auto g = run_couette("gui");
  EXPECT_EQ(g.code, 2) << g.out;
  EXPECT_NE(g.out.find("COUETTE_BUILD_GUI"), std::string::npos) << g.out;
}
#endif
