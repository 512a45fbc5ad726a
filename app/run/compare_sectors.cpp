#include "app/run/couette_commands.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "sim/profiles.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace couette::app {

int couette_compare_sectors(const std::string& a, const std::string& b) {
  auto load = [](const std::string& dir, double& V, double& theta) {
    const fs::path d(dir);
    std::ifstream in(d / "summary.json");
    if (!in) throw SceneError(dir + ": no summary.json (not a couette run folder?)");
    json j;
    try {
      in >> j;
    } catch (const std::exception&) {
      throw SceneError((d / "summary.json").string() + ": malformed JSON");
    }
    if (!j.contains("V_theta") || !j.contains("Theta"))
      throw SceneError((d / "summary.json").string() + ": not the summary of a couette shear run");
    V = j["V_theta"].get<double>();
    theta = j["Theta"].get<double>();
    if (!fs::exists(d / "profiles.csv")) throw SceneError(dir + ": no profiles.csv");
    try {
      return read_csv((d / "profiles.csv").string());
    } catch (const std::runtime_error& e) { throw SceneError(e.what()); }
  };
  double Va, Vb, Ta, Tb;
  const auto pa = load(a, Va, Ta), pb = load(b, Vb, Tb);
  if (!pa.column("v_theta") || !pb.column("v_theta"))
    throw SceneError("profiles.csv lacks a v_theta column");
  // Appendix A: the error of the smaller sector against the larger one (the reference).
  const bool a_small = Ta <= Tb;
  const double eps = a_small ? sector_error(pa, Va, pb, Vb) : sector_error(pb, Vb, pa, Va);
  std::printf(
      "epsilon = %.6g  (Theta %s = %.6g vs Theta %s = %.6g, V_theta %.6g / %.6g; relative L1 error "
      "of V_theta - v_theta(r))\n",
      eps, a_small ? a.c_str() : b.c_str(), std::min(Ta, Tb), a_small ? b.c_str() : a.c_str(),
      std::max(Ta, Tb), Va, Vb);
  if (std::fabs(Va - Vb) > 1e-12 * std::max(1.0, std::fabs(Va)))
    std::fprintf(stderr, "couette: warning: the two runs have different V_theta\n");
  return kExitOk;
}

} // namespace couette::app
