// The snapshot hand-off between the simulation thread and the renderer, and the intents the UI
// queues. Built without GL so that it runs under ThreadSanitizer (-DCOUETTE_TSAN=ON), where a
// data race fails the test run.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "app/sim_thread.hpp"
#include "app/snapshot_exchange.hpp"
#include "sim/builders.hpp"

using namespace couette;
using namespace std::chrono_literals;

namespace {
// A snapshot whose content tells whether it was torn: every x equals the grain count and the
// time equals it too.
void make(Snapshot& s, std::size_t n) {
  s.x.assign(n, float(n));
  s.y.assign(n, float(n));
  s.time = double(n);
  s.contacts.resize(n / 2);
}
bool consistent(const Snapshot& s) {
  if (s.time != double(s.x.size()) || s.y.size() != s.x.size() || s.contacts.size() != s.x.size() / 2) return false;
  for (float v : s.x)
    if (v != float(s.x.size())) return false;
  return true;
}

World small_box() {
  BoxSpec b;
  b.n = 120;
  b.phi = 0.5;
  b.speed = 1;
  double Lx, Ly;
  Grains g = box_grains(b, Lx, Ly);
  Domain d;
  d.kind = Domain::Kind::PeriodicBox;
  d.Lx = Lx;
  d.Ly = Ly;
  return World(std::move(g), d, WorldConfig{});
}

template <class F> bool wait_for(F&& pred, std::chrono::milliseconds limit = 5000ms) {
  const auto t0 = std::chrono::steady_clock::now();
  while (!pred()) {
    if (std::chrono::steady_clock::now() - t0 > limit) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}
} // namespace

TEST(SnapshotExchange, ConcurrentPublishAndCopyNeverTears) {
  SnapshotExchange ex;
  std::atomic<bool> done{false};
  constexpr int publishes = 3000;
  std::thread producer([&] {
    Snapshot s;
    for (int k = 1; k <= publishes; ++k) {
      make(s, std::size_t(k % 97 + 1));
      ex.publish(s);
    }
    done = true;
  });
  Snapshot out;
  std::uint64_t seen = 0, last = 0;
  int copies = 0;
  while (!done || ex.version() != seen) {
    if (ex.copy_if_newer(out, seen)) {
      ++copies;
      ASSERT_TRUE(consistent(out)) << "torn snapshot at version " << seen;
      ASSERT_GT(seen, last); // versions only go up
      last = seen;
    }
  }
  producer.join();
  EXPECT_EQ(seen, std::uint64_t(publishes));
  EXPECT_GT(copies, 0);
}

TEST(SimThread, PublishesWhenAskedAndAppliesIntents) {
  SimThread sim(small_box());
  Snapshot s;
  std::uint64_t seen = 0;
  ASSERT_TRUE(sim.latest(s, seen)); // a snapshot exists before the first step
  EXPECT_EQ(s.step, 0u);
  EXPECT_EQ(s.x.size(), 120u);

  sim.step_once();
  sim.request_snapshot();
  ASSERT_TRUE(wait_for([&] { return sim.latest(s, seen) && s.step == 1; }));
  EXPECT_FALSE(sim.playing());

  sim.play();
  // Consume as a renderer would, while the simulation runs.
  std::uint64_t last_step = 1;
  for (int frame = 0; frame < 60; ++frame) {
    sim.request_snapshot();
    std::this_thread::sleep_for(2ms);
    if (sim.latest(s, seen)) {
      EXPECT_GE(s.step, last_step);
      last_step = s.step;
      EXPECT_EQ(s.x.size(), s.vx.size());
    }
  }
  EXPECT_GT(last_step, 1u);
  sim.pause();
  sim.reset();
  sim.request_snapshot();
  ASSERT_TRUE(wait_for([&] {
    sim.request_snapshot(); // as the renderer does every frame
    sim.latest(s, seen);
    return s.step == 0 && !sim.playing();
  }));
  EXPECT_DOUBLE_EQ(s.time, 0.0);
}

TEST(SimThread, StepsPerFrameLimitsStepsPerRequest) {
  SimThread sim(small_box());
  sim.set_steps_per_frame(10);
  sim.play();
  Snapshot s;
  std::uint64_t seen = 0;
  sim.latest(s, seen);
  ASSERT_TRUE(wait_for([&] { return sim.playing(); }));
  for (int k = 0; k < 5; ++k) {
    sim.request_snapshot();
    std::this_thread::sleep_for(20ms);
  }
  sim.request_snapshot();
  ASSERT_TRUE(wait_for([&] { return sim.latest(s, seen); }));
  // Each request grants 10 steps; 6 requests, so at most 60 (and the thread had time for all).
  EXPECT_LE(s.step, 60u);
  EXPECT_GE(s.step, 10u);
}

TEST(SimThread, TasksRunOnTheSimulationThreadBetweenSteps) {
  SimThread sim(small_box());
  std::atomic<std::thread::id> where{};
  std::atomic<bool> ran{false};
  sim.run_task([&](World&) { where = std::this_thread::get_id(); ran = true; });
  ASSERT_TRUE(wait_for([&] { return ran.load(); }));
  EXPECT_NE(where.load(), std::this_thread::get_id());
  sim.run_task([](World&) { throw std::runtime_error("disk full"); });
  ASSERT_TRUE(wait_for([&] { return !sim.error().empty(); }));
  EXPECT_EQ(sim.error(), "disk full");
}
