// `couette campaign`: every chain of a campaign file (app/study/campaign/).
#include <memory>

#include "app/cli/commands.hpp"
#include "app/study/campaign/campaign_command.hpp"

namespace couette::app {

Command add_campaign_command(CLI::App& app) {
  auto co = std::make_shared<CampaignOptions>();
  auto* camp = app.add_subcommand("campaign",
                                  "couette: every chain of a campaign file (scenes x wall speeds), "
                                  "resumable, here or on Slurm; DIR/report/ at the end");
  camp->add_option("file", co->file, "campaign file (TOML), e.g. assets/campaigns/quick.toml")
      ->required();
  camp->add_option("--out", co->out, "output folder (default: the campaign's campaign.out)");
  camp->add_option("--jobs", co->jobs,
                   "runs at once on this machine (default: the cores available)")
      ->check(CLI::PositiveNumber);
  camp->add_flag("--status", co->status,
                 "print the state of every run (whichever mode ran it) and exit");
  camp->add_flag("--report", co->report,
                 "(re)write DIR/report/ from the runs done so far and exit");
  camp->add_flag(
      "--slurm", co->slurm,
      "submit one Slurm job per run, chained with --dependency=afterok, instead of running here");
  camp->add_flag("--dry-run", co->dry_run,
                 "with --slurm: write the job scripts and print the sbatch commands only");
  camp->add_option("--partition", co->partition,
                   "with --slurm: partition (default: the campaign's slurm.partition)");
  camp->add_option("--time", co->time,
                   "with --slurm: time limit of each job, HH:MM:SS (default: slurm.time)");
  camp->add_option("--sbatch", co->sbatch,
                   "with --slurm: a further sbatch option for every job, e.g. --sbatch=--account=X "
                   "(repeatable)");
  camp->add_option("--one", co->one,
                   "run only CHAIN/V_x (what each local child and each Slurm job executes)");
  camp->add_flag("--quiet", co->quiet, "print nothing but errors");
  return {camp, [co] { return couette_campaign(*co); }};
}

} // namespace couette::app
