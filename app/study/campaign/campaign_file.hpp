#pragma once
// Campaign files (TOML): which scenes, which wall speeds, which scene overrides, where the
// results go, and the defaults of the Slurm mode. Parsing is a pure function of the text so a
// fuzz harness can call it; scenes are read and validated separately (check_campaign_scenes).
#include <filesystem>
#include <string>
#include <vector>

#include "sim/scene.hpp"

namespace couette::app {

// One-line, user-facing error "FILE: key: reason" (exit code 2 at the command line, like a
// scene error).
struct CampaignError : SceneError {
  using SceneError::SceneError;
};

// One cell sheared at each V of the chain, from the highest down, each run from the previous
// one's final state (the paper's protocol).
struct CampaignChain {
  std::string name;              // folder name under the campaign's output, e.g. "R25"
  std::string scene;             // scene file, relative to the campaign file's folder
  std::vector<std::string> sets; // campaign-wide sets first, then the chain's own
  std::vector<double> V;         // sorted from the highest down
};

struct SlurmDefaults {
  std::string partition;         // empty: the cluster's default partition
  std::string time = "24:00:00"; // time limit of each job
  int cpus_per_task = 1;
  std::vector<std::string> extra; // further sbatch options, verbatim
};

struct Campaign {
  std::string source; // the file it came from, for messages
  std::string name;
  std::string out;                // default output folder (--out overrides it)
  long long checkpoint_every = 0; // periodic checkpoint of each run, in steps (0: none)
  std::vector<CampaignChain> chains;
  SlurmDefaults slurm;
};

// Parses and validates a campaign's text; `filename` names it in errors. Throws CampaignError
// (one line: file, key, reason) on any problem; never anything else.
Campaign parse_campaign(const std::string& text, const std::string& filename);
// Reads the file (CampaignError when it cannot be read) and parses it.
Campaign load_campaign(const std::filesystem::path& path);

// The scene file of a chain, resolved against the campaign file's folder.
std::filesystem::path chain_scene_path(const Campaign&, const CampaignChain&);
// The scene a run of the chain uses: the scene file, the chain's sets, drive.V_theta = V.
Scene chain_scene(const Campaign&, const CampaignChain&, double V);
// Loads every chain's scene with its sets at every V (a scene error names the chain).
void check_campaign_scenes(const Campaign&);

// Folder name of a run at V under its chain's folder ("V_2.5"): the same text as `couette
// sweep` uses, so a sweep's folders and a campaign's are alike.
std::string run_folder(double V);

} // namespace couette::app
