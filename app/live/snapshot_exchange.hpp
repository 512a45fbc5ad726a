#pragma once
// The hand-off of snapshots from the simulation thread to the renderer. The producer fills a
// snapshot with no lock held and swaps it in under the lock; the consumer copies the latest
// under the same short lock and draws from its copy with no lock held (as MuJoCo's simulate
// does), so neither side ever waits for the other's work.
#include <cstdint>
#include <mutex>
#include <utility>

#include "sim/snapshot.hpp"

namespace couette::app {

class SnapshotExchange {
public:
  // Producer: hands over `s` (its content is swapped with the previous latest, whose buffers
  // the producer then reuses, so steady state allocates nothing).
  void publish(Snapshot& s) {
    std::lock_guard lk(m_);
    std::swap(latest_, s);
    ++version_;
  }
  // Consumer: copies the latest snapshot into `out` if it is newer than `seen`, and updates
  // `seen`. Returns whether it copied.
  bool copy_if_newer(Snapshot& out, std::uint64_t& seen) const {
    std::lock_guard lk(m_);
    if (version_ == seen) return false;
    out = latest_;
    seen = version_;
    return true;
  }
  std::uint64_t version() const {
    std::lock_guard lk(m_);
    return version_;
  }

private:
  mutable std::mutex m_;
  Snapshot latest_;
  std::uint64_t version_ = 0;
};

} // namespace couette::app
