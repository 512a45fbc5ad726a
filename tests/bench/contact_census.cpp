// Contact census of a sheared state (docs/fidelity.md, issue 9): continues a checkpoint for a
// number of steps and prints, per 1 d band of the grain centres from the inner wall, the
// coordination number and mobilisation under each candidate definition, the share of grains
// with fewer than two contacts (rattlers) and of wall contacts, and the time series of Z in a
// chosen band (is the zone steady?). A measuring tool, not a test.
//   contact_census CKPT STEPS EVERY [r_lo r_hi [V_theta mu]]
// r_lo, r_hi: band of the time series, from Ri. V_theta, mu: start the shear of a prepared
// (frictionless, resting) state first, as ShearRun does, to follow the transient.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "sim/checkpoint.hpp"
#include "sim/contact_census.hpp"

using namespace couette;

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: contact_census CKPT STEPS EVERY [r_lo r_hi]\n");
    return 2;
  }
  World w = load_checkpoint(argv[1]);
  const long steps = std::atol(argv[2]), every = std::max(1L, std::atol(argv[3]));
  const double t_lo = argc > 5 ? std::atof(argv[4]) : 12, t_hi = argc > 5 ? std::atof(argv[5]) : 20;
  if (argc > 7) {
    w.set_friction(std::atof(argv[7]));
    w.walls_mut().Omega = std::atof(argv[6]) / w.walls().Ri;
    w.walls_mut().pressure_control = true;
  }
  const double Ri = w.walls().Ri, mu = w.config().material.mu;
  const std::size_t nf = w.grains().n_free;
  enum { N, Zf, Zh, Zs, Zs1, Zs3, Rat, Znr, Nnr, Wall, NC };
  const int nb = static_cast<int>(std::ceil(w.walls().Ro - Ri)) + 4;
  std::vector<std::vector<double>> acc(nb, std::vector<double>(NC, 0.0));
  std::vector<double> zf(nf), zh(nf), zs(nf), zs1(nf), zs3(nf), wall(nf);
  std::printf("# time series: t Z(fn!=0) Z(h>0) M in band [%g, %g) from Ri\n", t_lo, t_hi);
  for (long s = 0; s < steps; ++s) {
    w.step();
    if ((s + 1) % every) continue;
    std::fill(zf.begin(), zf.end(), 0);
    std::fill(zh.begin(), zh.end(), 0);
    std::fill(zs.begin(), zs.end(), 0);
    std::fill(zs1.begin(), zs1.end(), 0);
    std::fill(zs3.begin(), zs3.end(), 0);
    std::fill(wall.begin(), wall.end(), 0);
    for (const Pair& p : w.pairs()) {
      if (!p.touching) continue;
      const bool c = is_contact(p), sl = is_sliding(p);
      const double ratio = p.fn > 0 ? std::fabs(p.ft) / (mu * p.fn) : 0;
      for (std::uint32_t k : {p.i, p.j}) {
        if (k >= nf) continue;
        zh[k] += 1;
        if (!c) continue;
        zf[k] += 1;
        zs[k] += sl;
        zs1[k] += ratio >= 1 - 1e-2; // within 1 % of the cap
        zs3[k] += ratio >= 1 - 1e-6;
        wall[k] += (p.i >= nf || p.j >= nf);
      }
    }
    double tz = 0, th = 0, ts = 0, tn = 0;
    for (std::size_t i = 0; i < nf; ++i) {
      const double d = std::hypot(w.grains().x[i], w.grains().y[i]) - Ri;
      const int b = std::clamp(static_cast<int>(std::floor(d)), 0, nb - 1);
      auto& a = acc[b];
      a[N] += 1;
      a[Zf] += zf[i];
      a[Zh] += zh[i];
      a[Zs] += zs[i];
      a[Zs1] += zs1[i];
      a[Zs3] += zs3[i];
      a[Rat] += zf[i] < 2;
      a[Wall] += wall[i];
      if (zf[i] >= 2) {
        a[Znr] += zf[i];
        a[Nnr] += 1;
      }
      if (d >= t_lo && d < t_hi) {
        tz += zf[i];
        th += zh[i];
        ts += zs[i];
        tn += 1;
      }
    }
    if (tn > 0)
      std::printf("%.3f %.4f %.4f %.4f\n", w.time(), tz / tn, th / tn, tz > 0 ? ts / tz : 0);
  }
  std::printf(
      "# band r-Ri  grains  Z(fn!=0)  Z(h>0)  M(strict)  M(1e-6)  M(1%%)  rattlers(Z<2)  "
      "Z(non-rattlers)  wall/Z\n");
  for (int b = 0; b < nb; ++b) {
    const auto& a = acc[b];
    if (a[N] == 0) continue;
    std::printf("%4d %8.1f %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f\n", b, a[N],
                a[Zf] / a[N], a[Zh] / a[N], a[Zf] > 0 ? a[Zs] / a[Zf] : 0,
                a[Zf] > 0 ? a[Zs3] / a[Zf] : 0, a[Zf] > 0 ? a[Zs1] / a[Zf] : 0, a[Rat] / a[N],
                a[Nnr] > 0 ? a[Znr] / a[Nnr] : 0, a[Zf] > 0 ? a[Wall] / a[Zf] : 0);
  }
  return 0;
}
