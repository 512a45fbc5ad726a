#include "app/study/campaign/campaign_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>

#include <toml++/toml.h>

namespace fs = std::filesystem;

namespace couette::app {

namespace {

// A speed as typed (17 digits round-trip a double).
std::string exact_text(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// Every message starts with the file and the key.
struct Where {
  std::string file;
  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    throw CampaignError(file + ": " + key + ": " + why);
  }
};

void only_keys(const Where& w, const toml::table& t, const std::string& prefix,
               const std::vector<std::string>& allowed) {
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    w.fail(prefix + key, "unknown key (known here: " + list + ")");
  }
}

std::string get_string(const Where& w, const toml::table& t, const std::string& prefix,
                       const char* key, std::string fallback) {
  const toml::node* n = t.get(key);
  if (!n) return fallback;
  if (!n->is_string()) w.fail(prefix + key, "must be a string");
  return n->as_string()->get();
}

long long get_integer(const Where& w, const toml::table& t, const std::string& prefix,
                      const char* key, long long fallback) {
  const toml::node* n = t.get(key);
  if (!n) return fallback;
  if (!n->is_integer()) w.fail(prefix + key, "must be an integer");
  return n->as_integer()->get();
}

std::vector<std::string> get_strings(const Where& w, const toml::table& t,
                                     const std::string& prefix, const char* key) {
  std::vector<std::string> out;
  const toml::node* n = t.get(key);
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) w.fail(prefix + key, "must be an array of strings");
  for (const auto& e : *a) {
    if (!e.is_string()) w.fail(prefix + key, "must be an array of strings");
    out.push_back(e.as_string()->get());
  }
  return out;
}

// Wall speeds: positive, finite, distinct; returned from the highest down (the paper's order).
std::vector<double> get_speeds(const Where& w, const toml::table& t, const std::string& prefix,
                               const char* key) {
  std::vector<double> V;
  const toml::node* n = t.get(key);
  if (!n) return V;
  const toml::array* a = n->as_array();
  if (!a || a->empty()) w.fail(prefix + key, "must be a non-empty array of wall speeds");
  for (const auto& e : *a) {
    double v = NAN;
    if (e.is_floating_point()) v = e.as_floating_point()->get();
    else if (e.is_integer()) v = static_cast<double>(e.as_integer()->get());
    else w.fail(prefix + key, "must be an array of numbers");
    if (!(v > 0) || !std::isfinite(v))
      w.fail(prefix + key, "wall speeds must be positive and finite");
    V.push_back(v);
  }
  std::sort(V.begin(), V.end(), std::greater<>());
  if (std::adjacent_find(V.begin(), V.end()) != V.end())
    w.fail(prefix + key, "a wall speed appears twice");
  // Each run's folder is named by its speed to 6 digits: two speeds closer than that would
  // write one folder.
  for (std::size_t k = 1; k < V.size(); ++k)
    if (run_folder(V[k]) == run_folder(V[k - 1]))
      w.fail(prefix + key, "wall speeds " + exact_text(V[k - 1]) + " and " + exact_text(V[k]) +
                               " would share the run folder " + run_folder(V[k]) +
                               " (they differ past its 6 significant digits)");
  return V;
}

// A scene override "section.key=value": the key must be one of the scene schema's, and the
// campaign itself owns drive.V_theta. Values are checked when the scenes are loaded.
void check_set(const Where& w, const std::string& where, const std::string& s) {
  const auto eq = s.find('=');
  if (eq == std::string::npos || eq == 0) w.fail(where, "'" + s + "': expected section.key=value");
  const std::string key = s.substr(0, eq);
  const auto& schema = scene_schema();
  if (std::none_of(schema.begin(), schema.end(), [&](const SceneKey& k) { return k.name == key; }))
    w.fail(where, "'" + s + "': unknown scene key '" + key + "'");
  if (key == "drive.V_theta") w.fail(where, "'" + s + "': the campaign sets drive.V_theta from V");
}

const toml::table* table_or_fail(const Where& w, const toml::node* n, const std::string& key) {
  if (!n) return nullptr;
  const toml::table* t = n->as_table();
  if (!t) w.fail(key, "must be a [table]");
  return t;
}

void parse_slurm(const Where& w, const toml::table& t, SlurmDefaults& s) {
  only_keys(w, t, "slurm.", {"partition", "time", "cpus_per_task", "extra"});
  s.partition = get_string(w, t, "slurm.", "partition", s.partition);
  s.time = get_string(w, t, "slurm.", "time", s.time);
  static const std::regex hms(R"((\d+-)?\d{1,3}:\d{2}:\d{2})");
  if (!std::regex_match(s.time, hms))
    w.fail("slurm.time", "'" + s.time + "': expected HH:MM:SS or D-HH:MM:SS");
  const long long c = get_integer(w, t, "slurm.", "cpus_per_task", s.cpus_per_task);
  if (c < 1 || c > 4096) w.fail("slurm.cpus_per_task", "must be in [1, 4096]");
  s.cpus_per_task = static_cast<int>(c);
  s.extra = get_strings(w, t, "slurm.", "extra");
}

} // namespace

Campaign parse_campaign(const std::string& text, const std::string& filename) {
  const Where w{filename};
  toml::table root;
  try {
    root = toml::parse(text, filename);
  } catch (const toml::parse_error& err) {
    const auto& b = err.source().begin;
    throw CampaignError(filename + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) +
                        ": malformed TOML: " + std::string(err.description()));
  }
  only_keys(w, root, "", {"campaign", "slurm", "chain"});
  Campaign c;
  c.source = filename;
  const toml::table* head = table_or_fail(w, root.get("campaign"), "campaign");
  if (!head) w.fail("campaign", "missing [campaign] table (name, V, ...)");
  only_keys(w, *head, "campaign.", {"name", "out", "V", "set", "checkpoint_every"});
  c.name = get_string(w, *head, "campaign.", "name", "");
  static const std::regex word(R"([A-Za-z0-9_.-]+)");
  if (!std::regex_match(c.name, word))
    w.fail("campaign.name", "must be a non-empty word of letters, digits, '_', '-', '.'");
  c.out = get_string(w, *head, "campaign.", "out", "out/campaign_" + c.name);
  if (c.out.empty()) w.fail("campaign.out", "must not be empty");
  c.checkpoint_every = get_integer(w, *head, "campaign.", "checkpoint_every", 0);
  if (c.checkpoint_every < 0) w.fail("campaign.checkpoint_every", "must be >= 0");
  const std::vector<double> V = get_speeds(w, *head, "campaign.", "V");
  const std::vector<std::string> sets = get_strings(w, *head, "campaign.", "set");
  for (const auto& s : sets) check_set(w, "campaign.set", s);

  if (const toml::table* s = table_or_fail(w, root.get("slurm"), "slurm"))
    parse_slurm(w, *s, c.slurm);

  const toml::node* chains = root.get("chain");
  const toml::array* arr = chains ? chains->as_array() : nullptr;
  if (!chains) w.fail("chain", "no [[chain]] (each names a scene)");
  if (!arr || !arr->is_array_of_tables())
    w.fail("chain", "must be an array of tables, written [[chain]]");
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::table& t = *arr->get(i)->as_table();
    const std::string p = "chain[" + std::to_string(i) + "].";
    only_keys(w, t, p, {"name", "scene", "V", "set"});
    CampaignChain ch;
    ch.scene = get_string(w, t, p, "scene", "");
    if (ch.scene.empty()) w.fail(p + "scene", "missing: the scene file of this chain");
    ch.name = get_string(w, t, p, "name", fs::path(ch.scene).stem().string());
    if (!std::regex_match(ch.name, word))
      w.fail(p + "name", "'" + ch.name + "': must be a word of letters, digits, '_', '-', '.'");
    // Each chain is the folder OUT/NAME: "." and ".." are no folder of their own (a run would
    // land in or above the campaign's), report/ and slurm/ are the campaign's.
    if (ch.name == "." || ch.name == ".." || ch.name == "report" || ch.name == "slurm")
      w.fail(p + "name", "'" + ch.name + "': names no folder of its own under the campaign's " +
                             "(., .., report and slurm are taken)");
    for (const auto& other : c.chains)
      if (other.name == ch.name)
        w.fail(p + "name", "'" + ch.name + "' names two chains (their folders would collide)");
    ch.V = get_speeds(w, t, p, "V");
    if (ch.V.empty()) ch.V = V;
    if (ch.V.empty()) w.fail(p + "V", "no wall speeds: give campaign.V or this chain's V");
    ch.sets = sets;
    for (const auto& s : get_strings(w, t, p, "set")) {
      check_set(w, p + "set", s);
      ch.sets.push_back(s);
    }
    c.chains.push_back(std::move(ch));
  }
  if (c.chains.empty()) w.fail("chain", "no [[chain]] (each names a scene)");
  return c;
}

Campaign load_campaign(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CampaignError(path.string() + ": cannot open campaign file");
  std::ostringstream os;
  os << in.rdbuf();
  return parse_campaign(os.str(), path.string());
}

fs::path chain_scene_path(const Campaign& c, const CampaignChain& ch) {
  const fs::path p(ch.scene);
  return p.is_absolute() ? p : fs::path(c.source).parent_path() / p;
}

Scene chain_scene(const Campaign& c, const CampaignChain& ch, double V) {
  const fs::path p = chain_scene_path(c, ch);
  try {
    Scene s = load_scene(p.string());
    s.set_all(ch.sets);
    s.set_value("drive.V_theta", V);
    if (c.checkpoint_every > 0) s.set_value("output.checkpoint_every", c.checkpoint_every);
    if (s.type() != "couette")
      throw SceneError(p.string() + ": scene.type: a campaign needs couette scenes");
    return s;
  } catch (const CampaignError&) { throw; } catch (const SceneError& e) {
    throw CampaignError(c.source + ": chain " + ch.name + ": " + e.what());
  }
}

void check_campaign_scenes(const Campaign& c) {
  for (const auto& ch : c.chains)
    for (double v : ch.V) chain_scene(c, ch, v);
}

std::string run_folder(double V) {
  std::ostringstream os;
  os << "V_" << V;
  return os.str();
}

} // namespace couette::app
