#include "app/study/converge/converge_variant.hpp"

#include <ctime>
#include <sstream>

namespace couette::app::converge {

double cpu_seconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

VaryLists parse_vary(const std::vector<std::string>& vary) {
  std::vector<std::pair<std::string, std::vector<std::string>>> out;
  for (const auto& v : vary) {
    const auto eq = v.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == v.size())
      throw SceneError("--vary " + v + ": expected section.key=a,b,c");
    std::vector<std::string> vals;
    std::stringstream ss(v.substr(eq + 1));
    std::string item;
    while (std::getline(ss, item, ',')) {
      if (item.empty()) throw SceneError("--vary " + v + ": empty value in the list");
      vals.push_back(item);
    }
    out.emplace_back(v.substr(0, eq), vals);
  }
  return out;
}

// Every combination of the lists, the last key varying fastest.
std::vector<Variant> cross_product(const Scene& base, const VaryLists& lists) {
  std::vector<Variant> out(1);
  for (const auto& [key, vals] : lists) {
    std::vector<Variant> next;
    for (const auto& v : out)
      for (const auto& x : vals) {
        Variant n = v;
        n.keys.emplace_back(key, x);
        next.push_back(n);
      }
    out = std::move(next);
  }
  const Scene defaults = default_scene();
  for (auto& v : out) {
    v.scene = base;
    v.is_default = true;
    try {
      // All of a variant's keys at once: Gear at dt/tc = 0.02 is valid although Gear alone at
      // the default dt is past its limit.
      std::vector<std::string> sets;
      for (const auto& [k, x] : v.keys) sets.push_back(k + "=" + x);
      v.scene.set_all(sets);
      for (const auto& [k, x] : v.keys)
        if (v.scene.values.at(k) != defaults.values.at(k)) v.is_default = false;
    } catch (const SceneError& e) {
      v.status =
          std::string("not run: ") + e.what(); // the scene gate: past a stability limit, bad value
      v.is_default = false;
    }
    v.dt_over_tc = v.scene.num("run.dt_over_tc");
  }
  return out;
}

} // namespace couette::app::converge
