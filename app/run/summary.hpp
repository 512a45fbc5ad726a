#pragma once
// summary.json and the exit code, written once for every command and scene type. A stage that
// stops early (a blow-up, a signal) passes what it knew to fail(); every other error (bad input,
// a checkpoint that cannot be read, a file that cannot be written) reaches app/cli/main.cpp,
// which passes it to fail() too, without a folder. Exit codes: 0 ok, 2 bad input or I/O,
// 3 blow-up, 128 + the signal when interrupted, 1 anything else.
#include <cstdint>
#include <exception>
#include <filesystem>
#include <optional>

#include <nlohmann/json.hpp>

#include "app/run/interrupt.hpp"
#include "sim/scene.hpp"
#include "sim/world.hpp"

namespace couette::app {

constexpr int kExitOk = 0;
constexpr int kExitBadInput = 2;
constexpr int kExitBlowUp = 3;

// What every summary.json starts with: the scene, the grains, `steps` stepped by this command in
// `wall_seconds`, the step's settings and health; "status": "ok".
nlohmann::json base_summary(const Scene& s, const World& w, double wall_seconds,
                            std::uint64_t steps);

// A JSON file written atomically (temporary file, then rename), so that a reader never sees
// half a file; write_summary: out/summary.json, the only place that writes it.
void write_json(const std::filesystem::path& path, const nlohmann::json& j);
void write_summary(const std::filesystem::path& out, const nlohmann::json& j);

// A stage that stopped before its end, and what it knew then.
struct StoppedStage {
  std::filesystem::path out;         // its folder (checkpoint.ckpt, last_good.ckpt)
  nlohmann::json summary;            // its summary so far; fail() adds why it stopped
  std::optional<std::uint64_t> step; // the world's step count, where the stage knows it
  bool preparing = false;            // stopped while preparing the cell
  const char* resume_with =
      nullptr; // what continues it: "run" or "prepare" --resume, or "sweep" again
};

// Runs `stage`; returns what stopped it early (an Interrupted or a BlowUp, for fail()), or null.
// Any other error goes on up.
template <class Stage> std::exception_ptr stopped_by(Stage&& stage) {
  try {
    stage();
  } catch (const Interrupted&) { return std::current_exception(); } catch (const BlowUp&) {
    return std::current_exception();
  }
  return nullptr;
}

// For the exception, `e`: one line on stderr and the exit code; with a stage stopped
// by a blow-up or a signal, its summary.json too (stage->summary is then what was written).
int fail(std::exception_ptr e, StoppedStage* stage = nullptr);

} // namespace couette::app
