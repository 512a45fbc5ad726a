#pragma once
// `couette campaign FILE --out DIR`: every chain of a campaign file, resumable, on this machine
// (child processes of this binary, one per run) or as Slurm jobs; --status and --report.
#include <filesystem>
#include <string>
#include <vector>

namespace couette::app {

struct CampaignOptions {
  std::string file;
  std::string out;                 // default: the campaign's campaign.out
  int jobs = 0;                    // runs at once on this machine (0: the cores available)
  bool status = false;             // only report the state of every run
  bool report = false;             // only (re)write DIR/report/
  bool slurm = false;              // submit one Slurm job per run instead of running here
  bool dry_run = false;            // with slurm: write the job scripts and print the commands
  std::string partition, time;     // override the campaign's [slurm] defaults
  std::vector<std::string> sbatch; // further sbatch options
  std::string one;                 // internal: run only CHAIN/V_x (what each child and job runs)
  bool quiet = false;
  bool force = false; // start although the cost estimate is absurd
};

int couette_campaign(const CampaignOptions&);

// DIR/report/ from the run folders under DIR (see campaign_report.cpp). Returns the exit code.
int write_campaign_report(const std::filesystem::path& campaign_file,
                          const std::filesystem::path& out, bool quiet);

} // namespace couette::app
