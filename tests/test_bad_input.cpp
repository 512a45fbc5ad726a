// Issue 12, "found by trying it": what a careless user typed, each answered by one line naming
// the problem (the file, the key or the option) and exit code 2, before anything is allocated or
// run; plus the exits that must leave the right files behind (blow-up, stale outputs).
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <chrono>
#include <cmath>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "sim/checkpoint.hpp"
#include "sim/number_text.hpp"
#include "sim/scene.hpp"

using namespace couette_test;
using nlohmann::json;

namespace {
const std::string kCell = std::string(COUETTE_SOURCE_DIR) + "/assets/scenes/couette_R25.toml";
const std::string kCollision = std::string(COUETTE_SOURCE_DIR) + "/assets/scenes/collision.toml";

struct Case {
  std::string args;   // after `couette`
  std::string expect; // in the one line
};

// `env`: a prefix to the command, e.g. "timeout 20" where the bug was a hang.
void expect_refused(const Case& c, const std::string& env = "") {
  const auto r = run_couette(c.args, env);
  EXPECT_EQ(r.code, 2) << c.args << "\n" << r.out;
  EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.args << "\n" << r.out;
  EXPECT_LE(lines(r.out), 2) << c.args << "\n"
                             << r.out; // CLI11 adds "Run with --help" to its own errors
}
} // namespace

TEST(FoundByTrying, EveryNumericKeyIsFiniteAndBounded) {
  const fs::path d = scratch("couette_bad_");
  const std::string o = " --out " + q((d / "o").string());
  for (const Case& c : std::vector<Case>{
           {"prepare " + q(kCell) + " --set cell.Ro_over_Ri=inf" + o,
            "cell.Ro_over_Ri: must be a finite number"},
           {"run " + q(kCell) + " --set steady.samples=9223372036854775807" + o,
            "steady.samples: must be in"},
           {"run " + q(kCell) + " --set steady.samples=4294967297" + o,
            "steady.samples: must be in"},
           {"run " + q(kCell) + " --set run.sort_every=4294967296" + o,
            "run.sort_every: must be in"},
           {"run " + q(kCell) + " --set grains.n=1000000000" + o, "grains.n: must be in"},
           {"run " + q(kCell) + " --set cell.n=1000000000" + o, "cell.n: must be in"},
           {"run " + q(kCell) + " --set profile.dr_fine=1e-9" + o, "profile.dr_fine"},
           {"run " + q(kCell) + " --set profile.dr_fine=1e-6" + o, "profile.dr_fine"},
           {"run " + q(kCell) + " --set cell.Ri=1e12" + o, "cell.Ri: must be in"},
           {"run " + q(kCell) + " --set cell.Ro_over_Ri=1e6" + o, "cell.Ro_over_Ri: must be in"},
           {"run " + q(kCollision) + " --set material.kappa=1e-300" + o,
            "material.kappa: must be in [10"},
           {"run " + q(kCell) + " --set profile.smooth=inf" + o,
            "profile.smooth: must be a finite number"},
           {"run " + q(kCell) + " --set drive.V_theta=nan" + o,
            "drive.V_theta: must be a finite number"},
       })
    expect_refused(c);
  // Every number key of the schema refuses inf, and its upper bound (if any) refuses 1e300.
  for (const auto& k : couette::scene_schema()) {
    if (k.fallback.index() != 2) continue;
    couette::Scene s = couette::default_scene();
    EXPECT_THROW(s.set(k.name + "=inf"), couette::SceneError) << k.name;
    EXPECT_THROW(s.set(k.name + "=1e300"), couette::SceneError) << k.name;
    EXPECT_THROW(s.set(k.name + "=nan"), couette::SceneError) << k.name;
  }
  fs::remove_all(d);
}

TEST(FoundByTrying, OptionsThatDoNotApplyAreRefusedNotIgnored) {
  const fs::path d = scratch("couette_bad_");
  const std::string o = " --out " + q((d / "o").string());
  for (const Case& c : std::vector<Case>{
           {"run " + q(kCollision) + " --from " + q((d / "nope.ckpt").string()) + o,
            "--from: only a couette scene"},
           {"run " + q(kCollision) + " --until-steady" + o, "--until-steady: only a couette scene"},
           {"run " + q(kCollision) + " --cache " + q(d.string()) + o,
            "--cache: only a couette scene"},
           {"run " + q(kCell) + " --from " + q((d / "nope.ckpt").string()) + o,
            "nope.ckpt: cannot open checkpoint"},
           {"run " + q(kCell) + " --from " + q(d.string()) + o, "is a folder, not a checkpoint"},
           {"run " + q(d.string()) + o, "is a folder, not a scene file"},
           {"run " + q(kCollision) + " --steps -5" + o, "--steps: must be >= 1"},
           {"run " + q(kCollision) + " --time nan" + o,
            "--time: must be a finite number (got 'nan')"},
           {"run " + q(kCollision) + " --frames 0" + o,
            "--frames: must be a positive number of steps (got 0)"},
           {"run --resume " + q((d / "none").string()), "no such folder"},
           {"run --resume " + q(d.string()) + " --set cell.n=10",
            "--resume: --set cannot be given"},
           {"run --resume " + q(d.string()) + " --layer-map",
            "--resume: --layer-map cannot be given"},
           {"run", "a scene file is required"},
       })
    expect_refused(c);
  fs::remove_all(d);
}

TEST(FoundByTrying, FileSystemErrorsExit2NamingTheFile) {
  const fs::path d = scratch("couette_bad_");
  std::ofstream(d / "afile") << "x";
  const std::string longpath = "/" + std::string(5000, 'a');
  for (const Case& c : std::vector<Case> {
         {"run " + q(kCollision) + " --out " + q((d / "afile").string()), (d / "afile").string()},
             {"run " + q(kCollision) + " --out " + q((d / "afile" / "sub").string()),
              (d / "afile").string()},
             {"run " + q(kCollision) + " --out " + q(longpath), "aaaa"},
#if COUETTE_HAVE_RENDER
             {"run " + q(kCollision) + " --movie " + q((d / "afile" / "m" / "x.mp4").string()) +
                  " --out " + q((d / "o").string()),
              "afile"},
#endif
       })
    expect_refused(c);
  // No display: the window cannot open; exit 2 with a hint, not 1 (a core-only build says it has no window).
  const auto g =
      run_couette("gui " + q(kCollision) + " --exit-after 1", "env -u DISPLAY -u WAYLAND_DISPLAY");
  EXPECT_EQ(g.code, 2) << g.out;
  EXPECT_NE(g.out.find(COUETTE_HAVE_GUI ? "no display" : "built without the window"),
            std::string::npos)
      << g.out;
  fs::remove_all(d);
}

TEST(FoundByTrying, BuilderErrorsNameTheSceneFile) {
  const auto r =
      run_couette("prepare " + q(kCell) + " --set cell.sector=0.001 --out /tmp/couette_never");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(r.out.find("couette: " + kCell + ": cell.sector"), 0u) << r.out;
}

TEST(FoundByTrying, BoxBlowUpSavesTheLastGoodState) {
  const fs::path d = scratch("couette_bad_");
  std::ofstream(d / "box.toml") << "[scene]\ntype = \"box\"\n";
  const auto r = run_couette("run " + q((d / "box.toml").string()) +
                             " --set grains.n=50 --set run.max_overlap=0.001 --steps 20000 --out " +
                             q((d / "o").string()));
  EXPECT_EQ(r.code, 3) << r.out;
  ASSERT_TRUE(fs::exists(d / "o" / "last_good.ckpt")) << r.out;
  couette::Checkpoint info;
  const couette::World w =
      couette::CheckpointIO::load((d / "o" / "last_good.ckpt").string(), &info);
  EXPECT_EQ(w.grains().n_free, 50u);
  const auto j = nlohmann::json::parse(slurp(d / "o" / "summary.json"));
  EXPECT_EQ(j["blow_up"]["last_good_checkpoint"], (d / "o" / "last_good.ckpt").string());
  fs::remove_all(d);
}

// A failed run into a folder that holds an older run leaves none of the older results beside
// its own summary.
// A folder holding another run (issue 20): an interrupted one (checkpoint.ckpt, which --resume
// continues) or a finished one is refused in one line saying what --force replaces, and left as
// it was; with --force every output of the older run goes, the VTK series and frames included
// (on main a run deleted an interrupted run's checkpoint without a word, and a rerun without
// --vtk left the older VTK files beside its summary).
TEST(FoundByTrying, StaleOutputsOfAnOlderRunAreRefusedThenRemovedWithForce) {
  const fs::path d = scratch("couette_bad_");
  const char* old[] = {"final.ckpt", "profiles.csv", "profiles_fine.csv", "law.csv",
                       "checkpoint.ckpt"};
  for (const char* f : old) std::ofstream(d / f) << "old";
  const std::string cmd =
      "run " + q(kCollision) + " --set run.max_overlap=0.001 --out " + q(d.string());
  expect_refused({cmd, "holds an interrupted run (checkpoint.ckpt"});
  expect_refused({cmd, "--force replaces it"});
  for (const char* f : old) EXPECT_EQ(slurp(d / f), "old") << f << " was touched";
  const auto r = run_couette(cmd + " --force");
  EXPECT_EQ(r.code, 3) << r.out;
  for (const char* f : old)
    EXPECT_FALSE(fs::exists(d / f)) << f << " of the older run is still there";
  EXPECT_TRUE(fs::exists(d / "summary.json"));
  // A finished run with its VTK series, then another without --vtk.
  const fs::path v = d / "v";
  ASSERT_EQ(run_couette("run " + q(kCollision) + " --quiet --vtk 20 --out " + q(v.string())).code,
            0);
  ASSERT_TRUE(fs::exists(v / "vtk") && fs::exists(v / "couette.pvd"));
  expect_refused({"run " + q(kCollision) + " --quiet --out " + q(v.string()),
                  "holds the results of another run (summary.json"});
  EXPECT_TRUE(fs::exists(v / "couette.pvd")) << "a refused run removed the older one's files";
  ASSERT_EQ(run_couette("run " + q(kCollision) + " --quiet --force --out " + q(v.string())).code,
            0);
  EXPECT_FALSE(fs::exists(v / "vtk")) << "the older run's VTK series is still there";
  EXPECT_FALSE(fs::exists(v / "couette.pvd"));
  fs::remove_all(d);
}

// Options that some path ignored (issue 20, item 3): --time over a scene's run.steps, --out "",
// --one "", --steps 0 (run.steps = 0 is the scene's default length), prepare --resume on a
// run's folder (on main it carried out the run).
TEST(FoundByTrying, OptionsThatSomePathIgnoredAreHonouredOrRefused) {
  const fs::path d = scratch("couette_bad_");
  std::ofstream(d / "box.toml") << "[scene]\ntype = \"box\"\n[grains]\nn = 50\n[run]\nsteps = 7\n";
  ASSERT_EQ(run_couette("run " + q((d / "box.toml").string()) + " --time 0.5 --quiet --out " +
                        q((d / "t").string()))
                .code,
            0);
  const auto j = json::parse(slurp(d / "t" / "summary.json"));
  EXPECT_GT(j["steps"].get<long long>(), 7) << "--time was ignored for the scene's run.steps";
  EXPECT_NEAR(j["sim_time"].get<double>(), 0.5, 0.01);
  expect_refused({"run " + q(kCollision) + " --out ''", "--out: an empty folder name"});
  expect_refused({"prepare " + q(kCell) + " --out ''", "--out: an empty folder name"});
  expect_refused({"run " + q(kCollision) + " --steps 0 --out " + q((d / "z").string()),
                  "--steps: must be >= 1"});
  const std::string tiny = std::string(COUETTE_SOURCE_DIR) + "/tests/data/campaign_tiny.toml";
  expect_refused({"campaign " + q(tiny) + " --one '' --out " + q((d / "c").string()),
                  "--one: an empty run name"});
  // A run interrupted (kill -9 after its first periodic checkpoint) is not a preparation.
  const fs::path r = d / "r";
  const pid_t pid = spawn("run " + q(kCell) +
                              " --set cell.Ri=6 --set cell.n=60 --set output.checkpoint_every=400 "
                              "--quiet --until-steady --out " +
                              q(r.string()),
                          d / "log");
  for (int k = 0; k < 60000 && !fs::exists(r / "checkpoint.ckpt"); ++k) ::usleep(1000);
  ::kill(pid, SIGKILL);
  wait_child(pid);
  ASSERT_TRUE(fs::exists(r / "checkpoint.ckpt"));
  expect_refused({"prepare --resume " + q(r.string()), "not a prepare"});
  EXPECT_TRUE(fs::exists(r / "checkpoint.ckpt"));
  fs::remove_all(d);
}

TEST(FoundByTrying, LongBoxRunPrintsProgress) {
  const fs::path d = scratch("couette_bad_");
  std::ofstream(d / "box.toml") << "[scene]\ntype = \"box\"\n";
  const auto r = run_couette("run " + q((d / "box.toml").string()) +
                             " --set grains.n=200 --set output.progress_every=0.01 --steps 6000 "
                             "--out " +
                             q((d / "o").string()));
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("box "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("steps/s"), std::string::npos) << r.out;
  fs::remove_all(d);
}

// TOML edge cases: duplicate keys, non-UTF-8 bytes, inline tables of the wrong type, a scene
// path and an output folder with spaces and non-ASCII characters.
TEST(FoundByTrying, TomlEdgeCases) {
  const fs::path d = scratch("couette_bad_");
  auto scene = [&](const std::string& name, const std::string& text) {
    std::ofstream(d / name, std::ios::binary) << text;
    return q((d / name).string());
  };
  expect_refused({"run " + scene("dup.toml", "[material]\nmu = 0.4\nmu = 0.5\n"), "dup.toml:3"});
  expect_refused({"run " + scene("dupsec.toml", "[material]\nmu = 0.4\n[material]\ne = 0.5\n"),
                  "dupsec.toml:3"});
  expect_refused({"run " + scene("utf8.toml", "[scene]\nname = \"\xff\xfe\"\n"), "utf8.toml:2"});
  expect_refused({"run " + scene("nan.toml", "[material]\nkappa = nan\n"), "material.kappa"});
  expect_refused({"run " + scene("inf.toml", "[drive]\nP = inf\n"), "drive.P"});
  expect_refused({"run " + scene("huge.toml", "[cell]\nn = 99999999999999999999\n"), "huge.toml"});
  expect_refused({"run " + scene("float_n.toml", "[cell]\nn = 1e9\n"), "cell.n: must be in"});
  // Spaces and non-ASCII in the paths work.
  const std::string odd = (d / "dossier é ☃").string();
  fs::create_directories(odd);
  std::ofstream(odd + "/scène 1.toml") << "[scene]\ntype = \"collision\"\nname = \"caf\xc3\xa9\"\n";
  const auto r =
      run_couette("run " + q(odd + "/scène 1.toml") + " --quiet --out " + q(odd + "/sortie ü"));
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(odd + "/sortie ü/summary.json"));
  fs::remove_all(d);
}

// Issue 20: a sweep value given twice (or two within the 6 digits of the folder names) would run
// twice into one folder and keep only the last run: refused before anything runs.
TEST(FoundByTrying, SweepRefusesTwoValuesForOneFolder) {
  const fs::path d = scratch("couette_bad_");
  const std::string o = " --out " + q((d / "o").string());
  expect_refused({"sweep " + q(kCell) + " --V 1,1" + o, "--V: 1 given twice"});
  expect_refused({"sweep " + q(kCell) + " --V 2,1,2.0" + o, "--V: 2 given twice"});
  expect_refused({"sweep " + q(kCell) + " --V 1.0000001,1.0000002" + o, "share the folder V_1"});
  EXPECT_FALSE(fs::exists(d / "o")) << "refused before anything was written";
  fs::remove_all(d);
}

// Issue 20, item 5: a cell whose cost is absurd (10^6 grains, Ri = 10^4, P = 1e-12, kappa =
// 1e12: about 10^16 particle-steps) is refused at once, in one line giving the estimate, the
// key that makes it large and how to insist, before any grain is built (on main: minutes of no
// progress, then "no equilibrium"). Each command that starts a long computation checks it.
TEST(FoundByTrying, AbsurdCostIsRefusedAtOnceWithTheEstimateAndTheKey) {
  const fs::path d = scratch("couette_bad_");
  const std::string huge =
      " --set cell.n=1000000 --set cell.Ri=10000 --set drive.P=1e-12 --set material.kappa=1e12";
  const std::string o = " --out " + q((d / "o").string());
  for (const std::string& cmd : {"run " + q(kCell) + huge + o, "prepare " + q(kCell) + huge + o,
                                 "run " + q(kCell) + huge + " --until-steady" + o,
                                 "sweep " + q(kCell) + huge + " --V 1,0.5" + o}) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = run_couette(cmd);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.code, 2) << cmd << "\n" << r.out;
    EXPECT_EQ(lines(r.out), 1) << cmd << "\n" << r.out;
    for (const char* part : {"particle-steps", "material.kappa", "--force", "1e+06 grains"})
      EXPECT_NE(r.out.find(part), std::string::npos) << part << " in " << r.out;
    EXPECT_LT(s, 20) << "refused only after " << s << " s"; // loaded machine: seconds, not minutes
  }
  // A box of 10^6 grains for 10^8 steps, likewise.
  std::ofstream(d / "box.toml") << "[scene]\ntype = \"box\"\n[grains]\nn = 1000000\n[run]\n"
                                   "steps = 100000000\n";
  const auto box = run_couette("run " + q((d / "box.toml").string()) + o);
  EXPECT_EQ(box.code, 2) << box.out;
  EXPECT_EQ(lines(box.out), 1) << box.out;
  EXPECT_NE(box.out.find("1e+14 particle-steps"), std::string::npos) << box.out;
  EXPECT_NE(box.out.find("change run.steps"), std::string::npos) << box.out;
  // The campaign prices all its runs.
  std::ofstream(d / "c.toml")
      << "[campaign]\nname = \"huge\"\nV = [1.0, 0.5]\nset = [\"cell.n=1000000\", "
         "\"cell.Ri=10000\", \"drive.P=1e-12\", \"material.kappa=1e12\"]\n"
         "[[chain]]\nscene = "
      << json(kCell).dump() << "\n";
  const auto c = run_couette("campaign " + q((d / "c.toml").string()) + o);
  EXPECT_EQ(c.code, 2) << c.out;
  EXPECT_NE(c.out.find("particle-steps"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("--force"), std::string::npos) << c.out;
  EXPECT_FALSE(fs::exists(d / "o" / "couette_R25")) << "nothing ran";
  // A reasonable run says what it will cost, in particle-steps and in time here.
  const auto ok =
      run_couette("run " + q(kCell) + " --set cell.Ri=6 --set cell.n=60 --steps 10" + o);
  EXPECT_EQ(ok.code, 0) << ok.out;
  EXPECT_NE(ok.out.find("particle-steps (preparation"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("shear 10 steps, 60 grains"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("on this machine at"), std::string::npos) << ok.out;
  fs::remove_all(d);
}

// Issue 20, items 4, 6 and 7: nonsense refused by the scene gate (exit 2) before anything runs,
// never a blow-up (exit 3) or an exit 0 that means nothing; messages that quote what was typed.
TEST(SecondPass, NonsenseIsRefusedBeforeAnythingRuns) {
  const fs::path d = scratch("couette_bad_");
  const std::string o = " --out " + q((d / "o").string());
  for (const Case& c : std::vector<Case>{
           {"run " + q(kCollision) + " --set cell.n=5" + o, "cell.n: has no effect on a collision"},
           {"run " + q(kCollision) + " --set box.phi=0.5" + o, "box.phi: has no effect"},
           {"run " + q(kCollision) + " --set drive.V_theta=2" + o, "drive.V_theta: has no effect"},
           {"converge " + q(kCollision) + " --vary drive.V_theta=1,2" + o,
            "--vary drive.V_theta=1: drive.V_theta: has no effect"},
           {"converge " + q(kCollision) + " --vary material.e=nan,0.5" + o,
            "material.e: must be a finite number"},
           {"converge " + q(kCollision) + " --vary material.mu=abc" + o, "expected a number"},
           {"converge " + q(kCollision) + " --vary run.dt_over_tc=-1" + o,
            "run.dt_over_tc: must be in (0, inf)"},
           // The build without rendering refuses both options whatever their value.
           {"run " + q(kCollision) + " --colouring xyz" + o,
            COUETTE_HAVE_RENDER ? "velocity, forces, mobilisation, spin, order, layer"
                                : "built without rendering"},
           {"run " + q(kCollision) + " --size 3x3" + o, "--size"},
           {"run " + q(kCollision) + " --vtk 0" + o,
            "--vtk: must be a positive number of steps (got 0)"},
           {"campaign " + q(std::string(COUETTE_SOURCE_DIR) + "/assets/campaigns/quick.toml") +
                " --slurm --dry-run --time abc" + o,
            "--time: expected a Slurm time limit"},
           {"run " + q(kCell) + " --set material.kappa=10" + o,
            "material.kappa: must be at least 10 / run.max_overlap"},
           {"run " + q(kCell) + " --set cell.n=1" + o, "cell.n: must be at least"},
           {"run " + q(kCell) + " --set prepare.approach_speed=100" + o,
            "prepare.approach_speed: must be at most"},
           {"run " + q(kCollision) + " --set collision.d1=1e-9" + o, "collision.d1: must be in"},
           {"run " + q(kCollision) + " --set material.e=1e308" + o,
            "material.e: must be in (0, 1] (got 1e+308)"},
           {"run " + q(kCell) + " --set material.e=5" + o, "--set material.e=5: material.e"},
       })
    expect_refused(c);
  fs::remove_all(d);
}

TEST(SecondPass, ControlCharacterInSetIsRefused) {
  couette::Scene s = couette::default_scene();
  try {
    s.set("material.mu=0.3\nmaterial.e=5");
    FAIL() << "a newline inside --set accepted";
  } catch (const couette::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("a control character"), std::string::npos) << e.what();
  }
  EXPECT_EQ(s.num("material.mu"), 0.4);
}

TEST(SecondPass, LimitsAndValuesNeverReadAlike) {
  // Gear's limit for the default material is 0.10797...: a value just past it must not print
  // as the limit itself.
  couette::Scene s = couette::default_scene();
  try {
    s.set_all({"run.integrator=gear", "run.dt_over_tc=0.107970000001"});
    FAIL() << "past the limit accepted";
  } catch (const couette::SceneError& e) {
    const std::string m = e.what();
    const auto got = m.find("(got ");
    ASSERT_NE(got, std::string::npos) << m;
    const auto comma = m.rfind(", ", got);
    EXPECT_NE(m.substr(comma + 2, got - comma - 3), m.substr(got + 5, m.size() - got - 6)) << m;
  }
}

// clipped_e: the gate's threshold is the inversion's floor, and the docs quote it.
TEST(SecondPass, ClippedEThresholdIsTheCodes) {
  const double floor = couette::clipped_e_floor();
  EXPECT_GT(floor, std::exp(-2.0));
  EXPECT_LT(floor, 0.1357);
  couette::Scene s = couette::default_scene();
  EXPECT_NO_THROW(s.set_all(
      {"material.normal=clipped_e", "material.e=" + couette::number_text(floor * (1 + 1e-9))}));
  couette::Scene t = couette::default_scene();
  EXPECT_THROW(t.set_all({"material.normal=clipped_e",
                          "material.e=" + couette::number_text(floor * (1 - 1e-4))}),
               couette::SceneError);
  EXPECT_NE(couette::describe_schema().find(couette::number_text(floor)), std::string::npos);
  // The README and docs/fidelity.md quote it to 5 digits (they said 0.13563, above the gate's
  // 0.135582: e = 0.1356 was accepted where the README said it would be refused).
  char five[32];
  std::snprintf(five, sizeof five, "%.5g", floor);
  for (const char* doc : {"README.md", "docs/fidelity.md"}) {
    const std::string text = slurp(fs::path(COUETTE_SOURCE_DIR) / doc);
    EXPECT_NE(text.find(five), std::string::npos) << doc << " does not quote " << five;
    EXPECT_EQ(text.find("0.13563"), std::string::npos) << doc << " quotes the old 0.13563";
  }
}

// Issue 20, item 7 and its class: a path of the wrong kind says what it is. On main a FIFO as a
// scene, a checkpoint or a campaign file hung, /dev/null ran the default scene, a folder as a
// campaign file was "missing [campaign] table", --resume FILE said "no such folder", --cache
// FILE ran the whole preparation first and a folder as --movie failed after the run (exit 1).
TEST(FoundByTrying, PathsOfTheWrongKindSayWhatTheyAre) {
  const fs::path d = scratch("couette_bad_");
  const std::string fifo = (d / "fifo").string(), file = (d / "afile").string(),
                    dir = (d / "adir").string(), o = " --out " + q((d / "o").string());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  std::ofstream(file) << "x";
  fs::create_directories(dir);
  std::vector<Case> cases{
      {"run " + q(fifo) + o, "is a FIFO, not a scene file"},
      {"run /dev/null" + o, "/dev/null: is a character device, not a scene file"},
      {"run " + q(kCell) + " --from " + q(fifo) + o, "is a FIFO, not a checkpoint"},
      {"run " + q(kCell) + " --from /dev/zero" + o, "is a character device, not a checkpoint"},
      {"campaign " + q(dir), "is a folder, not a campaign file"},
      {"campaign " + q(fifo), "is a FIFO, not a campaign file"},
      {"converge-replot " + q(fifo) + " --out x.png", "is a FIFO, not a converge.json"},
      {"converge-replot " + q(dir) + " --out x.png", "is a folder, not a converge.json"},
      {"run --resume " + q(file), "is a file, not a run folder"},
      {"prepare --resume " + q(fifo), "is a FIFO, not a run folder"},
      {"compare-sectors " + q(file) + " " + q(dir), "is a file, not a run folder"},
      {"run " + q(kCollision) + " --out " + q(file), "is a file, not a folder"},
      {"run " + q(kCollision) + " --out /dev/null", "is a character device, not a folder"},
      {"campaign " + q(std::string(COUETTE_SOURCE_DIR) + "/tests/data/campaign_tiny.toml") +
           " --out " + q(file),
       "is a file, not a folder"},
      {"run " + q(kCell) + " --cache " + q(file) + o, "--cache: " + file + ": is a file"},
  };
  if (COUETTE_HAVE_RENDER) {
    cases.push_back(
        {"run " + q(kCollision) + " --movie " + q(dir) + o, "is a folder, not a movie"});
    cases.push_back({"run " + q(kCollision) + " --movie " + q(fifo) + o, "is a FIFO"});
    cases.push_back({"run " + q(kCollision) + " --movie m.avi" + o, "ending in .mp4"});
  }
  for (const Case& c : cases) expect_refused(c, "timeout 20"); // 124 where it hung or ran
  fs::remove_all(d);
}

// Issue 20, item 7: `--steps 99999999999999999999` was quoted back as 9223372036854775807 (CLI11
// saturates), and 010 ran 8 steps (read as octal). Every integer option: the value as typed and
// "overflows"; a number past a scene key's range names the option, not the scene file.
TEST(FoundByTrying, IntegerOptionsOverflowingAreQuotedAsTyped) {
  const fs::path d = scratch("couette_bad_");
  const std::string o = " --out " + q((d / "o").string()), big = " 99999999999999999999";
  const std::string tiny = q(std::string(COUETTE_SOURCE_DIR) + "/tests/data/campaign_tiny.toml");
  std::vector<Case> cases{
      {"run " + q(kCollision) + " --steps" + big + o, "--steps: 99999999999999999999 overflows"},
      {"run " + q(kCollision) + " --vtk" + big + o, "--vtk: 99999999999999999999 overflows"},
      {"run " + q(kCollision) + " --frames" + big + o, "--frames: 99999999999999999999 overflows"},
      {"campaign " + tiny + " --jobs 3000000000" + o, "--jobs: 3000000000 overflows"},
      {"converge " + q(kCollision) + " --vary run.dt_over_tc=0.02,0.03 --batches 3000000000" + o,
       "--batches: 3000000000 overflows"},
      {"run " + q(kCollision) + " --steps 0x10" + o, "--steps: expected a whole number"},
      {"run " + q(kCollision) + " --time 1e999" + o, "--time: 1e999 overflows"},
      {"run " + q(kCollision) + " --steps 2000000000000" + o, "couette: --steps: run.steps:"},
  };
  if (COUETTE_HAVE_GUI)
    for (const char* opt : {"--exit-after", "--steps-per-frame", "--pin"})
      cases.push_back({"gui " + q(kCollision) + " " + opt + big,
                       std::string(opt) + ": 99999999999999999999 overflows"});
  for (const Case& c : cases) expect_refused(c);
  const auto ten = run_couette("run " + q(kCollision) + " --quiet --steps 010" + o);
  ASSERT_EQ(ten.code, 0) << ten.out;
  EXPECT_EQ(json::parse(slurp(d / "o" / "summary.json"))["steps"], 10);
  fs::remove_all(d);
}

// Issue 20, item 3's class in `gui`: --out "" wrote into out/, and with --headless every window
// option (--size, --cache, --exit-after, ...) was silently dropped; a folder given with --out
// holding another run was replaced without a word; negative window numbers meant "no limit".
TEST(FoundByTrying, GuiOptionsAreUsedOrRefused) {
  if (!COUETTE_HAVE_GUI) GTEST_SKIP() << "built without the window (no gui command)";
  const fs::path d = scratch("couette_bad_");
  const std::string gui = "gui " + q(kCollision), o = " --out " + q((d / "o").string());
  std::vector<Case> cases{{gui + " --headless --out ''", "--out: an empty folder name"},
                          {gui + " --force", "--force: only with --headless"},
                          {gui + " --max-fps -1", "--max-fps: must be >= 0"},
                          {gui + " --max-fps nan", "--max-fps: must be a finite number"},
                          {gui + " --exit-after -3", "--exit-after: must be a positive number"},
                          {gui + " --steps-per-frame -5", "--steps-per-frame: must be >= 0"},
                          {gui + " --pin -5", "--pin: must be a grain id"}};
  for (const char* opt : {"--size 640x480", "--cache c", "--exit-after 5", "--colouring spin",
                          "--classroom", "--trails", "--max-fps 10"})
    cases.push_back(
        {gui + " --headless " + opt + o,
         std::string(opt).substr(0, std::string(opt).find(' ')) + ": not used by --headless"});
  for (const Case& c : cases) expect_refused(c);
  ASSERT_EQ(run_couette("run " + q(kCollision) + " --quiet" + o).code, 0);
  expect_refused({gui + " --headless" + o, "holds the results of another run"});
  const auto forced = run_couette(gui + " --headless --force" + o, "COUETTE_FFMPEG=/nonexistent");
  EXPECT_EQ(forced.code, 0) << forced.out;
  fs::remove_all(d);
}
