#pragma once
// The variants of `couette converge` and what each one ran and measured, shared by the files of
// the study, one job each:
//   converge_variant.cpp  the --vary lists and their cross product
//   converge_measure.cpp  a variant's run and statistics, its errors against the reference
//   converge_report.cpp   converge.csv, converge.json's variants, converge.png
//   converge_state.cpp    what an interrupted converge keeps, and takes back on a rerun
//   converge_command.cpp  the commands (converge, converge-replot)
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/scene.hpp"

namespace couette::app::converge {

using Clock = std::chrono::steady_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// An error is "resolved" when it is at least this many times its statistical uncertainty
// (two standard errors: a difference of pure noise passes it about one time in twenty).
constexpr double kResolved = 2.0;

inline double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
// The process's CPU seconds: the cost figure that load on a shared machine barely changes
// (with run.threads = 1, the stepping thread's time).
double cpu_seconds();

struct Measured {
  double value = kNaN, se = kNaN; // mean and its standard error
};
// A radial profile averaged over batches: mean and standard error per bin.
struct ProfileStat {
  std::vector<double> r, mean, se;
};
struct Error {
  double error = kNaN, sigma = kNaN; // |variant - reference| and its uncertainty
  double ratio() const { return sigma > 0 ? error / sigma : kNaN; }
  bool resolved() const { return std::isfinite(ratio()) && ratio() >= kResolved; }
};

struct Variant {
  std::vector<std::pair<std::string, std::string>> keys; // the varied keys' values
  Scene scene;
  std::string status = "ok";
  bool ran = false, is_default = false, reference = false;
  bool kept = false; // restored from an interrupted converge's converge_state.json
  double wall_s = kNaN, cpu_s = kNaN, sim_time = kNaN, travel = kNaN, steps = 0, rebuilds = 0,
         n_free = 0, dt_over_tc = kNaN;
  std::map<std::string, Measured> obs;
  std::map<std::string, ProfileStat> profiles;
  std::map<std::string, Error> err;
  std::string label() const {
    std::string s;
    for (const auto& [k, v] : keys) s += (s.empty() ? "" : " ") + k + "=" + v;
    return s.empty() ? "(scene as given)" : s;
  }
  double cost_per_time() const { return sim_time > 0 ? wall_s / sim_time : kNaN; }
  // The cost the front is drawn and chosen against: steps per unit of wall travel (couette) or of
  // simulated time (collision). Deterministic, unlike wall seconds on a shared machine (those
  // are in the CSV and JSON); Gear's step costs a little more than Verlet's, so it favours Gear.
  double step_cost(bool couette) const {
    const double per = couette ? travel : sim_time;
    return per > 0 ? steps / per : kNaN;
  }
  double cost_per_travel() const { return travel > 0 ? wall_s / travel : kNaN; }
  double cpu_per_travel() const { return travel > 0 ? cpu_s / travel : kNaN; }
  double particle_steps_per_s() const { return wall_s > 0 ? n_free * steps / wall_s : kNaN; }
  double worst_ratio() const {
    double w = kNaN;
    for (const auto& [k, e] : err)
      if (std::isfinite(e.ratio())) w = std::isfinite(w) ? std::max(w, e.ratio()) : e.ratio();
    return w;
  }
  bool any_resolved() const {
    for (const auto& [k, e] : err)
      if (e.resolved()) return true;
    return false;
  }
};

using VaryLists = std::vector<std::pair<std::string, std::vector<std::string>>>;
// "section.key=a,b,c" of each --vary; SceneError on a malformed one.
VaryLists parse_vary(const std::vector<std::string>& vary);
// Every combination of the lists, each a Variant of `base` (status says why one cannot run).
std::vector<Variant> cross_product(const Scene& base, const VaryLists& lists);

// Runs a collision variant, measuring against the closed forms of the contact law.
void run_collision_variant(Variant& v);
// Runs a couette variant from the checkpoint `from`, its measurement in `batches` batches;
// `progress(phase, fraction)` as it goes.
void run_couette_variant(Variant& v, const std::string& from, int batches,
                         const std::function<void(const std::string&, double)>& progress);
// The most accurate variant that ran (the smallest dt, Gear before Verlet), or vs.size().
std::size_t choose_reference(const std::vector<Variant>& vs);
// v's errors against the reference variant, in units of their combined scatter.
void errors_against(Variant& v, const Variant& ref);

// What an interrupted converge keeps (converge_state.cpp): DIR/converge_state.json, each
// finished variant's measurements under the inputs that made them (`state_key`).
nlohmann::json state_key(const std::string& scene_source, const Scene& base,
                         const std::vector<std::string>& vary, const std::string& from,
                         int batches);
nlohmann::json variant_state(const Variant& v);
// The variants an interrupted converge of the same inputs finished (marked kept); how many.
int restore_finished(std::vector<Variant>& vs, const std::filesystem::path& file,
                     const nlohmann::json& key);

std::string csv(const std::vector<Variant>& vs, const std::vector<std::string>& keys);
nlohmann::json to_json(const Variant& v);
// converge.png: each error against the step cost; built without render/, says it is not drawn.
void draw_png(const std::filesystem::path& png, const std::vector<Variant>& vs, bool couette,
              const std::string& title);

} // namespace couette::app::converge
