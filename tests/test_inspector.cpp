// The inspector's contacts (app/live/grain_contacts.hpp): on a sheared steady state, the contacts
// it lists for a grain are exactly the World's contacts of that grain as the profiles count
// them (sim/contact_census.hpp: no overlapping pair with a clipped Fn = 0), and its record
// since pinning counts each snapshot once and restarts with a new grain.
#include <gtest/gtest.h>

#include "app/live/grain_contacts.hpp"
#include "app/run/snapshot_fill.hpp"
#include "app/run/steady_start.hpp"
#include "sim/contact_census.hpp"
#include "sim/scene.hpp"
#include "steady_fixture.hpp"

using namespace couette;
using namespace couette::app;

TEST(Inspector, ListsExactlyTheWorldsContactsOfEachGrain) {
  auto shipped = couette::testing::shipped_R25_steady();
  ASSERT_TRUE(shipped.state) << shipped.why;
  World& w = shipped.state->world;
  for (int k = 0; k < 50; ++k) w.step();
  Snapshot s;
  fill_snapshot(w, s);
  std::vector<std::size_t> touching(s.x.size(), 0), sliding(s.x.size(), 0);
  std::size_t clipped = 0;
  for (const Pair& p : w.pairs()) {
    if (is_contact(p)) ++touching[p.i], ++touching[p.j];
    if (is_sliding(p)) ++sliding[p.i], ++sliding[p.j];
    clipped += p.touching && !is_contact(p);
  }
  // The state has overlapping pairs whose force the clip cancelled (which were listed).
  EXPECT_GT(clipped, 0u);
  std::size_t with = 0, without = 0;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const std::vector<std::size_t> c = contacts_of(s, i);
    ASSERT_EQ(c.size(), touching[i]) << "grain " << i;
    std::size_t sl = 0;
    for (std::size_t k : c) {
      EXPECT_TRUE(s.contacts[k].i == i || s.contacts[k].j == i);
      EXPECT_GT(s.contacts[k].fn, 0.0f);
      sl += s.contacts[k].sliding;
    }
    ASSERT_EQ(sl, sliding[i]) << "grain " << i;
    if (s.kind[i] == GrainKind::Free) (c.empty() ? without : with) += 1;
  }
  // A sheared dense cell: most grains touch another, and the list is not trivially empty.
  EXPECT_GT(with, without);
}

TEST(Inspector, RecordCountsEachSnapshotOnceAndRestartsForANewGrain) {
  ContactRecord r;
  r.add(5, 100, 0);
  r.add(5, 100, 0); // the same snapshot drawn again
  r.add(5, 200, 3);
  r.add(5, 300, 1);
  EXPECT_EQ(r.snapshots, 3);
  EXPECT_DOUBLE_EQ(r.fraction_in_contact(), 2.0 / 3);
  EXPECT_DOUBLE_EQ(r.mean_contacts(), 4.0 / 3);
  r.add(7, 300, 2);
  EXPECT_EQ(r.snapshots, 1);
  EXPECT_EQ(r.id, 7);
  EXPECT_DOUBLE_EQ(r.fraction_in_contact(), 1.0);
}
