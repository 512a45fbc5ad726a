#pragma once
// The one loop that steps a stage of any cell command (a Preparation or a ShearRun) in chunks.
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "app/run/interrupt.hpp"
#include "app/run/progress.hpp"
#include "app/run/stage_state.hpp"
#include "sim/atomic_file.hpp"
#include "sim/checkpoint.hpp"
#include "sim/scene.hpp"
#include "sim/world.hpp"

namespace couette::app {

// Steps a stage (a Preparation or a ShearRun) to its end in chunks, with what a long stage
// needs around it: progress, periodic checkpoints, frames, a copy of the last good state in
// memory for a blow-up, a stop at a signal.
struct StageDriver {
  StageDriver(World& w_, const Scene& s_, std::filesystem::path out_, Progress& p_,
              std::string label_)
      : w(w_), scene(s_), out(std::move(out_)), progress(p_), label(std::move(label_)) {}
  World& w;
  const Scene& scene;
  std::filesystem::path out;
  Progress& progress;
  std::string label;
  std::string last_good; // serialized state of the last chunk that completed
  // Periodic checkpoints (out/checkpoint.ckpt, what --resume continues from): every
  // checkpoint_every steps and every checkpoint_seconds of wall-clock time, at chunk ends.
  std::uint64_t checkpoint_every = 0, last_checkpoint = 0;
  double checkpoint_seconds = 0;
  Clock::time_point last_checkpoint_time = Clock::now();
  CheckpointMeta meta;
  // The protocol state a periodic checkpoint carries: `context` (command, options, what came
  // before this stage), the stage's own state, and the wall-clock seconds spent so far.
  StageContext context;
  std::function<nlohmann::json()> stage_state;
  double prior_seconds = 0; // spent before a --resume
  Clock::time_point t_start = Clock::now();

  void save_periodic() {
    Checkpoint ck = info();
    if (stage_state)
      ck.state = encode_checkpoint_state({context, stage_state(), prior_seconds + since(t_start)});
    CheckpointIO::save(w, ck, (out / "checkpoint.ckpt").string());
    last_checkpoint = w.step_count();
    last_checkpoint_time = Clock::now();
  }
  std::function<CheckpointMeta()> meta_now; // when set, the metadata at the time of saving
  // Frames: frame() at the start and after every frame_every steps of the stage (chunks end
  // there, so frames are evenly spaced in steps whatever the chunk size).
  std::uint64_t frame_every = 0;
  std::function<void()> frame;
  std::uint64_t chunk = 200; // steps between progress checks (and the status callback's samples)

  Checkpoint info() const { return Checkpoint{scene, (meta_now ? meta_now() : meta).text()}; }

  template <class Stage, class Status> void drive(Stage& st, Status status) {
    const auto t0 = Clock::now();
    const std::uint64_t s0 = w.step_count();
    last_checkpoint = s0;
    last_good = CheckpointIO::serialize(w, info());
    std::uint64_t good_step = s0;
    std::uint64_t next_frame = frame_every;
    if (frame_every && frame) frame();
    try {
      loop(st, status, t0, s0, good_step, next_frame);
    } catch (const BlowUp&) {
      // The contract: the last good state is saved, whatever stage blew up.
      write_file_atomic((out / "last_good.ckpt").string(), last_good);
      throw;
    }
  }

  template <class Stage, class Status>
  void loop(Stage& st, Status& status, Clock::time_point t0, std::uint64_t s0,
            std::uint64_t& good_step, std::uint64_t& next_frame) {
    while (!st.done()) {
      std::uint64_t n = chunk;
      if (frame_every && frame) n = std::min(n, next_frame - (w.step_count() - s0));
      st.advance(n);
      if (frame_every && frame && w.step_count() - s0 >= next_frame) {
        frame();
        next_frame += frame_every;
      }
      // Every 5000 steps a copy of the state stays in memory for a blow-up report.
      if (w.step_count() - good_step >= 5000) {
        last_good = CheckpointIO::serialize(w, info());
        good_step = w.step_count();
      }
      const double el = since(t0);
      const double rate = el > 0 ? (w.step_count() - s0) / el : 0;
      const double f = st.fraction();
      status(el, rate, f);
      if ((checkpoint_every && w.step_count() - last_checkpoint >= checkpoint_every) ||
          (checkpoint_seconds > 0 && since(last_checkpoint_time) >= checkpoint_seconds))
        save_periodic();
      if (interrupt_signal()) {
        // A whole chunk of steps is done: the state is a consistent one to continue from.
        save_periodic();
        throw Interrupted(interrupt_signal());
      }
    }
  }
};

// Periodic checkpoints as the scene asks (output.checkpoint_every, output.checkpoint_seconds).
void set_checkpoint_cadence(StageDriver& d, const Scene& scene);

} // namespace couette::app
