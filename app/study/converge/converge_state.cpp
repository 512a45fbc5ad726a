// What an interrupted `couette converge` keeps: DIR/converge_state.json, each finished
// variant's measurements (exact doubles: JSON numbers round-trip), under the inputs that made
// them. The same command again takes those and runs the rest; every variant starts from the same
// state, so the front is the uninterrupted one's (its costs are measured again only where run
// again).
#include <filesystem>
#include <fstream>
#include <variant>

#include <nlohmann/json.hpp>

#include "app/study/converge/converge_variant.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace couette::app::converge {

namespace {

json scene_json(const Scene& s) {
  json j = json::object();
  for (const auto& [k, v] : s.values) std::visit([&, &k = k](const auto& x) { j[k] = x; }, v);
  return j;
}

} // namespace

json state_key(const std::string& scene_source, const Scene& base,
               const std::vector<std::string>& vary, const std::string& from, int batches) {
  std::error_code ec;
  const auto size = from.empty() ? 0 : fs::file_size(from, ec);
  return {{"scene", scene_source}, {"values", scene_json(base)}, {"vary", vary},
          {"from", from},          {"from_bytes", size},         {"batches", batches}};
}

namespace {

json num_json(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }
double json_num(const json& x) { return x.is_number() ? x.get<double>() : kNaN; }

} // namespace

json variant_state(const Variant& v) {
  json j{{"status", v.status},
         {"ran", v.ran},
         {"wall_s", num_json(v.wall_s)},
         {"cpu_s", num_json(v.cpu_s)},
         {"sim_time", num_json(v.sim_time)},
         {"travel", num_json(v.travel)},
         {"steps", v.steps},
         {"rebuilds", v.rebuilds},
         {"n_free", v.n_free}};
  for (const auto& [k, m] : v.obs) j["obs"][k] = {num_json(m.value), num_json(m.se)};
  for (const auto& [k, e] : v.err) j["err"][k] = {num_json(e.error), num_json(e.sigma)};
  for (const auto& [k, p] : v.profiles) {
    json& q = j["profiles"][k];
    for (std::size_t i = 0; i < p.r.size(); ++i)
      q.push_back({num_json(p.r[i]), num_json(p.mean[i]), num_json(p.se[i])});
  }
  return j;
}

namespace {

void restore_variant(Variant& v, const json& j) {
  v.kept = true;
  v.ran = j.at("ran").get<bool>();
  v.status = j.at("status").get<std::string>();
  v.wall_s = json_num(j.at("wall_s"));
  v.cpu_s = json_num(j.at("cpu_s"));
  v.sim_time = json_num(j.at("sim_time"));
  v.travel = json_num(j.at("travel"));
  v.steps = json_num(j.at("steps"));
  v.rebuilds = json_num(j.at("rebuilds"));
  v.n_free = json_num(j.at("n_free"));
  const json none = json::object();
  const json& obs = j.contains("obs") ? j["obs"] : none;
  const json& err = j.contains("err") ? j["err"] : none;
  const json& profiles = j.contains("profiles") ? j["profiles"] : none;
  for (const auto& [k, m] : obs.items()) v.obs[k] = {json_num(m.at(0)), json_num(m.at(1))};
  for (const auto& [k, e] : err.items()) v.err[k] = {json_num(e.at(0)), json_num(e.at(1))};
  for (const auto& [k, rows] : profiles.items()) {
    ProfileStat& p = v.profiles[k];
    for (const auto& row : rows) {
      p.r.push_back(json_num(row.at(0)));
      p.mean.push_back(json_num(row.at(1)));
      p.se.push_back(json_num(row.at(2)));
    }
  }
}

} // namespace

int restore_finished(std::vector<Variant>& vs, const fs::path& file, const json& key) {
  std::ifstream in(file);
  if (!in) return 0;
  int n = 0;
  try {
    const json st = json::parse(in);
    if (st.at("key") != key) return 0; // another converge's: this one starts afresh
    for (auto& v : vs)
      if (const auto it = st.at("variants").find(v.label()); it != st["variants"].end()) {
        restore_variant(v, *it);
        ++n;
      }
  } catch (const json::exception& e) {
    throw SceneError(file.string() + ": not a converge state (" + e.what() +
                     "); remove it to start afresh");
  }
  return n;
}

} // namespace couette::app::converge
