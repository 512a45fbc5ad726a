#pragma once
// What the inspector (app/panel_inspector.cpp) says about the pinned grain's contacts: the
// contacts of the latest snapshot that involve it, and a running record since it was pinned.
// Near a fast wall a grain is in flight between collisions much of the time (at V_theta = 1
// a second-layer grain of R25 touches nothing in about half the snapshots: Z < 1 there), so
// "0 contacts" is often the truth of the instant, and the record says how typical it is.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sim/snapshot.hpp"

namespace couette::app {

// Indices into s.contacts of the contacts of grain i (either end).
inline std::vector<std::size_t> contacts_of(const Snapshot& s, std::size_t i) {
  std::vector<std::size_t> k;
  for (std::size_t c = 0; c < s.contacts.size(); ++c)
    if (s.contacts[c].i == i || s.contacts[c].j == i) k.push_back(c);
  return k;
}

// Snapshots seen since the grain `id` was pinned, how many showed it in contact, and the sum
// of its contact numbers; a new id starts a new record.
struct ContactRecord {
  std::int64_t id = -1;
  std::uint64_t last_step = 0;
  long long snapshots = 0, in_contact = 0, contacts = 0;
  // Counts a snapshot once (the window draws the same one over several frames).
  void add(std::int64_t grain_id, std::uint64_t step, std::size_t n) {
    if (grain_id != id) *this = ContactRecord{grain_id, step, 0, 0, 0};
    else if (step == last_step && snapshots > 0) return;
    last_step = step;
    ++snapshots;
    in_contact += n > 0;
    contacts += (long long)n;
  }
  double fraction_in_contact() const { return snapshots ? double(in_contact) / snapshots : 0; }
  double mean_contacts() const { return snapshots ? double(contacts) / snapshots : 0; }
};

} // namespace couette::app
