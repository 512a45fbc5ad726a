#pragma once
// What counts as a contact and as a sliding contact for the internal variables of Appendix C
// (Z, contacts per flowing grain with wall contacts included; M = Z_s / Z), written once for the
// profiles, the plots and the census tool. docs/fidelity.md measures the alternatives.
#include <vector>

#include "sim/world.hpp"

namespace couette {

// A contact is an overlapping pair that carries a normal force. Under the clipped law a pair
// can still overlap with Fn = 0 (the damping has cancelled the spring: the contact is ending
// and transmits nothing); under the unclipped law the attractive end of a contact (Fn < 0)
// is still a contact.
inline bool is_contact(const Pair& p) { return p.touching && p.fn != 0; }
// Sliding: the Coulomb cap was reached at the force evaluation that moved the grains to this
// state (the law then sets |Ft| = mu Fn exactly). Only a compressed contact mobilises friction.
inline bool is_sliding(const Pair& p) { return is_contact(p) && p.fn > 0 && p.sliding; }

// Contacts and sliding contacts of each free grain (size n_free), both grains of a free pair
// counted, a contact with a wall grain counted for its free grain.
void count_contacts(const World& w, std::vector<double>& z, std::vector<double>& zs);

} // namespace couette
