#include "app/run/stage_state.hpp"

#include "sim/checkpoint.hpp"
#include "sim/run_state.hpp"

using nlohmann::json;

namespace couette::app {

namespace {

json preparation_json(const PreparationRecord& p) {
  json j = report_json(p.report);
  j["wall_seconds"] = p.wall_seconds;
  return j;
}

PrepareReport report_of(const json& j) {
  PrepareReport r;
  r.equilibrium = j.at("equilibrium").get<bool>();
  r.time = j.at("prepare_time").get<double>();
  r.steps = j.at("prepare_steps").get<std::uint64_t>();
  r.Ro_start = j.at("Ro_start").get<double>();
  r.Ro = j.at("Ro").get<double>();
  r.kinetic_per_grain = j.at("kinetic_energy_per_grain").get<double>();
  r.wall_speed = j.at("wall_speed").get<double>();
  r.sigma_rr = j.at("sigma_rr_outer_over_P").get<double>();
  r.solid_fraction = j.at("solid_fraction").get<double>();
  r.torque_imbalance = j.at("torque_imbalance").get<double>();
  return r;
}

ShearStart start_of(const json& j) {
  ShearStart s;
  s.from = j.value("from", std::string());
  s.from_cache = j.value("from_cache", false);
  if (j.contains("travel_before")) s.travel_before = j["travel_before"].get<double>();
  if (j.contains("preparation"))
    s.preparation = PreparationRecord{report_of(j["preparation"]),
                                      j["preparation"].at("wall_seconds").get<double>()};
  s.cached_as = j.value("cached_as", std::string());
  return s;
}

AnnulusLayout layout_of(const json& j) {
  AnnulusLayout l;
  l.Ro_rest = j.at("Ro_rest").get<double>();
  l.inner_grains = j.at("inner_wall_grains").get<std::size_t>();
  l.outer_grains = j.at("outer_wall_grains").get<std::size_t>();
  l.deposit_fraction = j.at("deposit_solid_fraction").get<double>();
  return l;
}

} // namespace

json report_json(const PrepareReport& r) {
  return {{"equilibrium", r.equilibrium},
          {"prepare_time", r.time},
          {"prepare_steps", r.steps},
          {"Ro_start", r.Ro_start},
          {"Ro", r.Ro},
          {"kinetic_energy_per_grain", r.kinetic_per_grain},
          {"wall_speed", r.wall_speed},
          {"sigma_rr_outer_over_P", r.sigma_rr},
          {"solid_fraction", r.solid_fraction},
          {"torque_imbalance", r.torque_imbalance}};
}

json layout_json(const AnnulusLayout& l) {
  return {{"Ro_rest", l.Ro_rest},
          {"inner_wall_grains", l.inner_grains},
          {"outer_wall_grains", l.outer_grains},
          {"deposit_solid_fraction", l.deposit_fraction}};
}

json start_json(const ShearStart& s) {
  json j = json::object();
  if (!s.from.empty()) j["from"] = s.from;
  if (s.from_cache) j["from_cache"] = true;
  if (s.travel_before) j["travel_before"] = *s.travel_before;
  if (s.preparation) j["preparation"] = preparation_json(*s.preparation);
  if (!s.cached_as.empty()) j["cached_as"] = s.cached_as;
  return j;
}

// The keys of a periodic checkpoint's state. A prepare command's checkpoint carries its layout
// and first step; a run's or a sweep's its options, and during shear its start.
std::string encode_checkpoint_state(const CheckpointState& st) {
  const StageContext& c = st.context;
  json j{{"command", c.command},
         {"scene_source", c.scene_source},
         {"stage", c.stage},
         {"stage_state", st.stage_state},
         {"wall_seconds", st.wall_seconds}};
  if (c.command == "prepare") {
    j["steps0"] = c.steps0;
    j["layout"] = c.layout ? layout_json(*c.layout) : json::object();
  } else {
    j["until_steady"] = c.until_steady;
    j["layer_map"] = c.layer_map;
    j["cache"] = c.cache;
    if (c.stage == "shear") {
      j["steps0"] = c.steps0;
      j["pre"] = start_json(c.start);
    }
  }
  return encode_run_state(j);
}

CheckpointState decode_checkpoint_state(const std::string& bytes, const std::string& name) {
  const json j = decode_run_state(bytes, name);
  CheckpointState st;
  StageContext& c = st.context;
  try {
    c.command = j.value("command", std::string());
    c.scene_source = j.value("scene_source", name);
    c.stage = j.value("stage", std::string());
    c.until_steady = j.value("until_steady", false);
    c.layer_map = j.value("layer_map", false);
    c.cache = j.value("cache", std::string());
    if (const auto it = j.find("layout"); it != j.end() && !it->empty()) c.layout = layout_of(*it);
    c.steps0 = j.value("steps0", std::uint64_t{0});
    if (const auto it = j.find("pre"); it != j.end()) c.start = start_of(*it);
    st.stage_state = j.value("stage_state", json());
    st.wall_seconds = j.value("wall_seconds", 0.0);
  } catch (const json::exception&) {
    throw CheckpointError(name + ": checkpoint's protocol state is corrupt");
  }
  return st;
}

std::string CheckpointMeta::text() const {
  json j{{"stage", stage}};
  if (drive) {
    j["V_theta"] = drive->V_theta;
    j["P"] = drive->P;
    j["travel_since_change"] = drive->travel_since_change;
  }
  return j.dump();
}

CheckpointMeta CheckpointMeta::parse(const std::string& text) {
  CheckpointMeta m;
  try {
    const json j = json::parse(text);
    m.stage = j.value("stage", std::string());
    if (j.contains("V_theta") && j.contains("P") && j.contains("travel_since_change"))
      m.drive = Drive{j["V_theta"].get<double>(), j["P"].get<double>(),
                      j["travel_since_change"].get<double>()};
  } catch (const std::exception&) {
    return CheckpointMeta{}; // older metadata (free text): nothing to count
  }
  return m;
}

} // namespace couette::app
