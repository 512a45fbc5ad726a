#pragma once
// The runs of a campaign and their state on disk, read the same way whichever mode ran them
// (local children or Slurm jobs): DIR/CHAIN/V_x/ holds summary.json when the run is complete
// (written last, atomically), started.json while a process runs it, submitted.json once a
// Slurm job was queued for it, and log.txt (its progress lines).
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/study/campaign/campaign_file.hpp"

namespace couette::app {

struct CampaignRun {
  std::size_t chain = 0, index = 0; // chain of the campaign, position in the chain
  double V = 0;
  std::string id;             // "CHAIN/V_x", what --one takes
  std::filesystem::path dir;  // DIR/CHAIN/V_x
  std::filesystem::path prev; // the predecessor's folder (empty for the first of a chain)
};

// Runs of each chain, in the chain's order (highest V first).
std::vector<std::vector<CampaignRun>> campaign_runs(const Campaign&,
                                                    const std::filesystem::path& out);

enum class RunState { Done, Failed, Running, Interrupted, Submitted, Waiting };
const char* to_string(RunState);

struct RunStatus {
  RunState state = RunState::Waiting;
  std::string detail;     // last progress line, job id, or the failure
  nlohmann::json summary; // summary.json when there is one
};

// A run is complete when its summary says ok and its final state is saved and loads.
bool run_complete(const std::filesystem::path& dir);
// Why DIR/final.ckpt cannot be continued from (one line), or "" when it loads.
std::string final_state_problem(const std::filesystem::path& dir);
RunStatus run_status(const CampaignRun&);

// The last non-empty line of a text file (progress lines of log.txt), or "".
std::string last_line(const std::filesystem::path&);
// Reads a JSON file; null when missing or unreadable (a run folder being written).
nlohmann::json read_json_or_null(const std::filesystem::path&);

} // namespace couette::app
