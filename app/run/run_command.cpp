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

#include "app/run/cost_estimate.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace couette::app {

namespace {

// The shear's steps when fixed (run.steps, run.time), else 0: the steady-state protocol.
double shear_steps_asked(const CouetteOptions& o, const Scene& s) {
  if (o.until_steady) return 0;
  if (s.integer("run.steps") > 0) return double(s.integer("run.steps"));
  if (s.num("run.time") > 0) return std::ceil(s.num("run.time") / estimated_dt(s));
  return 0;
}

} // namespace

std::string check_couette_cost(const CouetteOptions& o, const Scene& s, bool shear, int runs) {
  CostEstimate e = estimate_couette(s, o.from.empty(), shear, shear_steps_asked(o, s), runs);
  e.what = s.source;
  return check_cost(e, o.force, o.quiet);
}

int couette_run(const CouetteOptions& opts) {
  const Scene scene = load_couette_scene(opts);
  CouetteOptions o = opts;
  o.cost_note = check_couette_cost(o, scene, true);
  const fs::path out = o.out.empty() ? fs::path(scene.str("output.dir")) : fs::path(o.out);
  check_output_folder(out, o.force, o.from);
  clear_stale_outputs(out, o.from);
  const OutputFolderGuard guard(out.string());
  Progress pr(o.quiet, scene.num("output.progress_every"));
  ShearStart start;
  int code = kExitOk;
  std::optional<World> w = start_or_report(o, scene, out, pr, start, code);
  if (!w) return code;
  const auto res = shear(*w, scene, o, out, pr, "", start, run_context(o, scene));
  if (!o.quiet && o.print_summary && res.code == kExitOk)
    std::printf("%s\n", res.summary.dump(2).c_str());
  return res.code;
}

} // namespace couette::app
