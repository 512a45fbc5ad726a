#include "app/run/box_steps.hpp"

#include <chrono>
#include <cstdio>
#include <string>

#include <unistd.h>

#include "app/run/stage_state.hpp"
#include "app/run/interrupt.hpp"
#include "sim/atomic_file.hpp"
#include "sim/checkpoint.hpp"

namespace couette::app {

void run_box_steps(World& w, const Scene& scene, std::uint64_t steps,
                   const std::filesystem::path& out, bool quiet) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  auto last_line = t0;
  const double every = scene.num("output.progress_every");
  const bool tty = ::isatty(2) == 1;
  const Checkpoint info{scene, CheckpointMeta::of("box").text()};
  std::string last_good = CheckpointIO::serialize(w, info);
  std::uint64_t good_at = 0;
  for (std::uint64_t done = 0; done < steps;) {
    const std::uint64_t k = std::min<std::uint64_t>(500, steps - done);
    try {
      w.run(k);
    } catch (const BlowUp&) {
      write_file_atomic((out / "last_good.ckpt").string(), last_good);
      throw;
    }
    done += k;
    if (done - good_at >= 5000) {
      last_good = CheckpointIO::serialize(w, info);
      good_at = done;
    }
    if (interrupt_signal()) {
      CheckpointIO::save(w, info, (out / "checkpoint.ckpt").string());
      throw Interrupted(interrupt_signal());
    }
    const auto now = Clock::now();
    if (!quiet && std::chrono::duration<double>(now - last_line).count() >= (tty ? 0.25 : every)) {
      last_line = now;
      const double el = std::chrono::duration<double>(now - t0).count();
      const double rate = el > 0 ? done / el : 0;
      std::fprintf(stderr,
                   tty ? "\rbox %5.1f%%  %.0f steps/s  left %.0fs\033[K"
                       : "box %5.1f%%  %.0f steps/s  left %.0fs\n",
                   100.0 * done / steps, rate, rate > 0 ? (steps - done) / rate : 0.0);
      std::fflush(stderr);
    }
  }
  if (!quiet && tty && std::chrono::duration<double>(Clock::now() - t0).count() >= 0.25)
    std::fprintf(stderr, "\n");
}

} // namespace couette::app
