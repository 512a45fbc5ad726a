#include "app/study/converge/converge_variant.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#if COUETTE_HAVE_RENDER
#include "render/plot_image.hpp"
#endif

namespace fs = std::filesystem;
using nlohmann::json;

namespace couette::app::converge {

// ---------------------------------------------------------------------------------------------
// Outputs

std::string num(double x) {
  if (!std::isfinite(x)) return "";
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

std::vector<std::string> error_names(const std::vector<Variant>& vs) {
  std::vector<std::string> names;
  for (const auto& v : vs)
    for (const auto& [k, e] : v.err)
      if (std::find(names.begin(), names.end(), k) == names.end()) names.push_back(k);
  return names;
}

std::string csv(const std::vector<Variant>& vs, const std::vector<std::string>& keys) {
  const auto names = error_names(vs);
  std::ostringstream os;
  for (const auto& k : keys) os << k << ',';
  os << "status,reference,default,steps,sim_time,wall_s,wall_s_per_time,wall_s_per_travel,particle_"
        "steps_per_s,rebuilds,cpu_s,cpu_s_per_travel";
  for (const auto& n : names)
    os << ',' << n << "_value," << n << "_se," << n << "_error," << n << "_sigma," << n << "_ratio,"
       << n << "_resolved";
  os << ",worst_ratio\n";
  for (const auto& v : vs) {
    for (const auto& [k, x] : v.keys) os << x << ',';
    std::string st = v.status;
    std::replace(st.begin(), st.end(), ',', ';');
    std::replace(st.begin(), st.end(), '"', '\'');
    os << '"' << st << "\"," << v.reference << ',' << v.is_default << ',' << v.steps << ','
       << num(v.sim_time) << ',' << num(v.wall_s) << ',' << num(v.cost_per_time()) << ','
       << num(v.cost_per_travel()) << ',' << num(v.particle_steps_per_s()) << ',' << v.rebuilds
       << ',' << num(v.cpu_s) << ',' << num(v.cpu_per_travel());
    for (const auto& n : names) {
      const auto o = v.obs.find(n.rfind("L2_", 0) == 0 ? std::string() : n);
      const auto e = v.err.find(n);
      os << ',' << (o != v.obs.end() ? num(o->second.value) : "") << ','
         << (o != v.obs.end() ? num(o->second.se) : "");
      if (e == v.err.end()) os << ",,,,";
      else
        os << ',' << num(e->second.error) << ',' << num(e->second.sigma) << ','
           << num(e->second.ratio()) << ','
           << (std::isfinite(e->second.ratio())
                   ? (e->second.resolved() ? "resolved" : "not resolved")
                   : "");
    }
    os << ',' << num(v.worst_ratio()) << '\n';
  }
  return os.str();
}

json to_json(const Variant& v) {
  json j;
  for (const auto& [k, x] : v.keys) j["keys"][k] = x;
  j["status"] = v.status;
  j["reference"] = v.reference;
  j["default"] = v.is_default;
  if (!v.ran) return j;
  auto n = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
  j["cost"] = {{"steps", v.steps},
               {"sim_time", n(v.sim_time)},
               {"wall_seconds", n(v.wall_s)},
               {"cpu_seconds", n(v.cpu_s)},
               {"cpu_seconds_per_unit_travel", n(v.cpu_per_travel())},
               {"wall_seconds_per_unit_time", n(v.cost_per_time())},
               {"wall_seconds_per_unit_travel", n(v.cost_per_travel())},
               {"particle_steps_per_second", n(v.particle_steps_per_s())},
               {"neighbour_rebuilds", v.rebuilds},
               {"steps_per_unit_travel", n(v.travel > 0 ? v.steps / v.travel : kNaN)}};
  for (const auto& [k, m] : v.obs)
    j["observables"][k] = {{"value", n(m.value)}, {"standard_error", n(m.se)}};
  for (const auto& [k, e] : v.err)
    j["errors"][k] = {
        {"error", n(e.error)},
        {"sigma", n(e.sigma)},
        {"ratio", n(e.ratio())},
        {"verdict", std::isfinite(e.ratio()) ? (e.resolved() ? "resolved" : "not resolved")
                                             : "no uncertainty"}};
  j["worst_ratio"] = n(v.worst_ratio());
  return j;
}

#if COUETTE_HAVE_RENDER
namespace {

// Curves: one per combination of the varied keys other than the time step (one per integrator
// when those are the two varied), points in order of cost.
std::map<std::string, std::vector<const Variant*>> curves(const std::vector<Variant>& vs) {
  std::map<std::string, std::vector<const Variant*>> out;
  for (const auto& v : vs) {
    if (!v.ran || v.status != "ok") continue;
    std::string label;
    for (const auto& [k, x] : v.keys)
      if (k != "run.dt_over_tc")
        label += (label.empty() ? "" : ", ") + (k == "run.integrator" ? x : k + "=" + x);
    if (label.empty()) label = to_string(v.scene.integrator());
    out[label].push_back(&v);
  }
  return out;
}

using Measure = std::function<double(const Variant&)>;

const ImU32 kCurveColours[] = {IM_COL32(31, 90, 180, 255), IM_COL32(220, 110, 20, 255),
                               IM_COL32(40, 150, 60, 255), IM_COL32(150, 50, 160, 255),
                               IM_COL32(180, 40, 40, 255)};

// One panel of converge.png: `value` (uncertainty `sigma`) of each variant that ran against its
// step cost, a curve per group of `curves`, the defaults marked, errors below `band` shaded.
class FrontPanel {
public:
  FrontPanel(const std::vector<Variant>& vs, bool couette, double band)
      : vs_(vs),
        couette_(couette),
        lo_(std::isfinite(band) ? band : 1e300),
        hi_(std::isfinite(band) ? band : -1e300) {
    p_.xlabel = couette ? "steps per unit wall travel" : "steps per unit simulated time";
    p_.logx = p_.logy = true;
    p_.band_top = band;
    def_.markers = true;
    def_.thickness = 14;
    def_.colour = IM_COL32(0, 0, 0, 255);
    def_.label = "default";
  }
  PlotSpec draw(const std::string& title, const std::string& ylabel, const Measure& value,
                const Measure& sigma) {
    p_.title = title;
    p_.ylabel = ylabel;
    int c = 0;
    for (const auto& [label, pts] : curves(vs_))
      add_curve(label, pts, kCurveColours[c++ % 5], value, sigma);
    if (!def_.x.empty()) p_.series.insert(p_.series.begin(), def_);
    if (lo_ < hi_) {
      p_.ymin = lo_ / 3;
      p_.ymax = hi_ * 3;
    }
    double x0 = 1e300, x1 = -1e300;
    for (const auto& v : vs_)
      if (v.ran && std::isfinite(cost(v))) {
        x0 = std::min(x0, cost(v));
        x1 = std::max(x1, cost(v));
      }
    if (x0 < x1) {
      p_.xmin = x0 / 1.5;
      p_.xmax = x1 * 1.5;
    }
    return p_;
  }

private:
  double cost(const Variant& v) const { return v.step_cost(couette_); }
  void add_curve(const std::string& label, std::vector<const Variant*> pts, ImU32 colour,
                 const Measure& value, const Measure& sigma) {
    std::sort(pts.begin(), pts.end(),
              [&](const Variant* a, const Variant* b) { return cost(*a) < cost(*b); });
    Series line, dots;
    ErrorBars bars;
    line.colour = dots.colour = bars.colour = colour;
    dots.markers = true;
    dots.thickness = 6;
    line.label = label;
    for (const Variant* v : pts) {
      const double y = value(*v), s = sigma(*v);
      if (!std::isfinite(y) || !(y > 0)) continue;
      line.x.push_back(cost(*v));
      line.y.push_back(y);
      dots.x.push_back(cost(*v));
      dots.y.push_back(y);
      bars.x.push_back(cost(*v));
      bars.y.push_back(y);
      bars.err.push_back(s);
      lo_ = std::min(lo_, std::isfinite(s) && y - s > 0 ? std::min(y, y - s) : y);
      hi_ = std::max(hi_, std::isfinite(s) ? y + s : y);
      if (v->is_default) {
        def_.x.push_back(cost(*v));
        def_.y.push_back(y);
      }
    }
    p_.series.push_back(line);
    p_.series.push_back(dots);
    p_.error_bars.push_back(bars);
  }

  const std::vector<Variant>& vs_;
  bool couette_;
  double lo_, hi_;
  PlotSpec p_;
  Series def_;
};

// The band of error `n`: errors below twice the typical uncertainty are not resolved. A
// collision's restitution and spin are deterministic: their uncertainty is round-off, no band.
double noise_band(const std::vector<Variant>& vs, const std::string& n, bool couette) {
  std::vector<double> sig;
  for (const auto& v : vs)
    if (auto it = v.err.find(n); it != v.err.end() && std::isfinite(it->second.sigma))
      sig.push_back(it->second.sigma);
  if (sig.empty() || !(couette || n == "contact_duration")) return kNaN;
  std::nth_element(sig.begin(), sig.begin() + sig.size() / 2, sig.end());
  return kResolved * sig[sig.size() / 2];
}

} // namespace

void draw_png(const fs::path& png, const std::vector<Variant>& vs, bool couette,
              const std::string& title) {
  std::vector<PlotSpec> plots;
  if (couette)
    plots.push_back(FrontPanel(vs, couette, kResolved)
                        .draw(
                            "worst error / uncertainty", "band: < 2",
                            [](const Variant& v) { return v.worst_ratio(); },
                            [](const Variant&) { return kNaN; }));
  for (const auto& n : error_names(vs)) {
    auto part = [n](double Error::*field) {
      return [n, field](const Variant& v) {
        auto it = v.err.find(n);
        return it == v.err.end() ? kNaN : it->second.*field;
      };
    };
    plots.push_back(FrontPanel(vs, couette, noise_band(vs, n, couette))
                        .draw(n, couette ? "|error| vs reference" : "|error| vs closed form",
                              part(&Error::error), part(&Error::sigma)));
  }
  const int columns = plots.size() > 6 ? 4 : (plots.size() > 2 ? 3 : int(plots.size()));
  const int rows = int((plots.size() + columns - 1) / columns);
  write_plot_grid_png(png, plots, columns, title, 480 * columns, 60 + 380 * rows);
}
#else
// A core-only build (COUETTE_BUILD_RENDER=OFF) writes the CSV and JSON; the picture needs OSMesa.
void draw_png(const fs::path& png, const std::vector<Variant>&, bool, const std::string&) {
  std::fprintf(
      stderr,
      "couette: %s not drawn: this couette is built without rendering (COUETTE_BUILD_RENDER=OFF)\n",
      png.string().c_str());
}
#endif

} // namespace couette::app::converge
