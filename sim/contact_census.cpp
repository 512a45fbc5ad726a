#include "sim/contact_census.hpp"

#include <algorithm>

namespace couette {

void count_contacts(const World& w, std::vector<double>& z, std::vector<double>& zs) {
  const std::size_t nf = w.grains().n_free;
  z.assign(nf, 0.0);
  zs.assign(nf, 0.0);
  for (const Pair& p : w.pairs()) {
    if (!is_contact(p)) continue;
    const double s = is_sliding(p) ? 1.0 : 0.0;
    for (const std::uint32_t k : {p.i, p.j})
      if (k < nf) {
        z[k] += 1;
        zs[k] += s;
      }
  }
}

} // namespace couette
