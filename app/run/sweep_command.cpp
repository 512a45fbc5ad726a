#include "app/run/cell_stages.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "sim/atomic_file.hpp"
#include "sim/checkpoint.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace couette::app {

namespace {

std::string fmt_V(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// The --V values, from the highest down (the SPEC's protocol: each run from the previous
// steady state); each must be positive and have a folder V_x of its own.
std::vector<double> sweep_speeds(const CouetteOptions& o) {
  if (o.V.empty()) throw SceneError("--V: give at least one V_theta value");
  for (double v : o.V)
    if (!(v > 0) || !std::isfinite(v))
      throw SceneError("--V: values must be positive (got " + fmt_V(v) + ")");
  std::vector<double> V = o.V;
  std::sort(V.begin(), V.end(), std::greater<>());
  // Each speed is the folder OUT/V_x (6 digits): a value given twice, or two closer than that,
  // would run into one folder and leave only the last run (issue 20).
  for (std::size_t k = 1; k < V.size(); ++k)
    if (fmt_V(V[k]) == fmt_V(V[k - 1]))
      throw SceneError("--V: " + fmt_V(V[k]) +
                       (V[k] == V[k - 1] ? " given twice"
                                         : " and a value within 6 digits of it would share the "
                                           "folder V_" +
                                               fmt_V(V[k])) +
                       " (each V_theta runs into its own folder V_x; give each once)");
  return V;
}

// A number of a summary, 0 where it is missing or null.
double number(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : 0.0;
}

// One row of sweep.csv from a run's summary; empty fields where it has null (no fit, no
// crossing of V/10).
std::string sweep_row(double V, const json& j) {
  auto field = [&](const char* key) -> std::string {
    if (!j.contains(key) || !j[key].is_number()) return "";
    char b[32];
    std::snprintf(b, sizeof b, "%.8g", j[key].get<double>());
    return b;
  };
  std::ostringstream row;
  row << fmt_V(V);
  for (const char* key : {"S", "S_profile", "V_plus", "S_predicted", "lambda_loc", "lambda_in",
                          "R_o_mean", "mu_min", "b", "nu_max", "a"})
    row << ',' << field(key);
  row << ',' << (j.contains("fit") ? j["fit"]["points"].get<int>() : 0) << ','
      << static_cast<int>(number(j, "samples")) << ','
      << (j.value("status", "") == "ok" ? "ok" : "error") << '\n';
  return row.str();
}

// An interrupted sweep of the same scene, speeds, overrides and start in `out`: the same command
// again continues it (issue 20) instead of refusing the folder.
bool continues_sweep(const fs::path& out, const Scene& scene, const CouetteOptions& o,
                     const std::vector<double>& V) {
  try {
    std::ifstream in(out / "summary.json");
    const json j = json::parse(in);
    return j.value("status", "") == "interrupted" && j.value("scene", "") == scene.source &&
           j.at("V_list") == json(V) && j.at("sets") == json(o.sets) &&
           j.at("from_checkpoint") == o.from;
  } catch (const std::exception&) { return false; }
}

// A finished run of the interrupted sweep: its summary says ok and its final state loads.
bool sweep_run_done(const fs::path& dir, json& summary) {
  try {
    std::ifstream in(dir / "summary.json");
    summary = json::parse(in);
    if (summary.value("status", "") != "ok") return false;
    (void)CheckpointIO::load((dir / "final.ckpt").string());
    return true;
  } catch (const std::exception&) { return false; }
}

// Where a continued sweep resumes the speed k0: its periodic checkpoint (with the sweep's state),
// else the previous speed's final state; nothing when it starts from the beginning.
std::optional<World> resume_point(const fs::path& out, const std::vector<double>& V, std::size_t k0,
                                  ShearStart& start, CheckpointState& st, std::string& name) {
  const fs::path ck = out / ("V_" + fmt_V(V[k0])) / "checkpoint.ckpt";
  if (std::error_code ec; fs::exists(ck, ec)) {
    Checkpoint info;
    World w = CheckpointIO::load(ck.string(), &info);
    st = decode_checkpoint_state(info.state, ck.string());
    if (st.context.command == "sweep" && st.context.stage == "shear") {
      name = ck.string();
      start = st.context.start;
      return w;
    }
  }
  if (k0 == 0) return std::nullopt;
  const fs::path prev = out / ("V_" + fmt_V(V[k0 - 1])) / "final.ckpt";
  start = ShearStart::from_file(prev.string());
  return CheckpointIO::load(prev.string());
}

} // namespace

int couette_sweep(const CouetteOptions& o) {
  Scene scene = load_couette_scene(o);
  const std::vector<double> V = sweep_speeds(o);
  CouetteOptions each_run = o; // the options of each run of the sweep
  each_run.until_steady = true;
  Scene slowest = scene; // the lowest speed takes the longest: every run priced at it
  slowest.set_value("drive.V_theta", V.back());
  each_run.cost_note = check_couette_cost(each_run, slowest, true, static_cast<int>(V.size()));
  const fs::path out = o.out.empty() ? fs::path(scene.str("output.dir")) : fs::path(o.out);
  const bool again = continues_sweep(out, scene, o, V);
  if (!again) {
    check_output_folder(out, o.force, o.from);
    clear_stale_outputs(out, o.from);
  }
  const OutputFolderGuard guard(out.string());
  Progress pr(o.quiet, scene.num("output.progress_every"));
  std::string table =
      "V_theta,S,S_profile,V_plus,S_predicted,lambda_loc,lambda_in,R_o_mean,mu_min,b,nu_max,a,fit_"
      "points,samples,status\n";
  json runs = json::array(), done;
  ShearStart start;
  CheckpointState st;
  std::size_t k0 = 0;
  for (; again && k0 < V.size() && sweep_run_done(out / ("V_" + fmt_V(V[k0])), done); ++k0) {
    table += sweep_row(V[k0], done);
    runs.push_back({{"V_theta", V[k0]},
                    {"dir", (out / ("V_" + fmt_V(V[k0]))).string()},
                    {"S", number(done, "S")},
                    {"status", "ok"}});
  }
  int code = kExitOk;
  std::string resumed_from;
  std::optional<World> w;
  if (k0 < V.size()) {
    if (again) w = resume_point(out, V, k0, start, st, resumed_from);
    if (!w) w = start_or_report(each_run, scene, out, pr, start, code);
    if (!w) return code;
  }
  StageContext ctx = run_context(each_run, scene);
  ctx.command = "sweep"; // what only the sweep continues: `run --resume` refuses it
  for (std::size_t k = k0; k < V.size(); ++k) {
    scene.set_value("drive.V_theta", V[k]);
    const fs::path dir = out / ("V_" + fmt_V(V[k]));
    char label[64];
    std::snprintf(label, sizeof label, "[%zu/%zu V=%s]", k + 1, V.size(), fmt_V(V[k]).c_str());
    const auto res = k == k0 && !resumed_from.empty()
                         ? shear(*w, scene, each_run, dir, pr, label, start, ctx, &st, resumed_from)
                         : shear(*w, scene, each_run, dir, pr, label, start, ctx);
    start = ShearStart::from_file((dir / "final.ckpt").string());
    const json& j = res.summary;
    table += sweep_row(V[k], j);
    write_file_atomic((out / "sweep.csv").string(), table);
    runs.push_back(
        {{"V_theta", V[k]}, {"dir", dir.string()}, {"S", number(j, "S")}, {"status", j["status"]}});
    if (res.code != kExitOk) {
      code = res.code;
      break;
    }
  }
  write_file_atomic((out / "sweep.csv").string(), table);
  json s{{"type", "couette"},
         {"scene", scene.source},
         {"sweep", runs},
         {"table", (out / "sweep.csv").string()},
         {"V_list", V},
         {"sets", o.sets},
         {"from_checkpoint", o.from},
         {"status", code == kExitOk ? "ok"
                    : code > 128    ? "interrupted"
                                    : "error in a run of the sweep"}};
  write_summary(out, s);
  if (!o.quiet) std::printf("%s", table.c_str());
  return code;
}

} // namespace couette::app
