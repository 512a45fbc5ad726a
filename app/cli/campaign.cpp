// `couette campaign`: every chain of a campaign file (app/study/campaign/).
#include <memory>
#include <regex>

#include "app/cli/commands.hpp"
#include "app/study/campaign/campaign_command.hpp"

namespace couette::app {

namespace {
// Slurm's time formats (sbatch --time): M, M:S, H:M:S, D-H, D-H:M, D-H:M:S. Anything else would
// go into every job script and fail only at submission, or not at all under --dry-run.
void check_slurm_time(const std::string& t) {
  static const std::regex format(R"(\d+(:\d{1,2}){0,2}|\d+-\d{1,2}(:\d{1,2}){0,2})");
  if (!t.empty() && !std::regex_match(t, format))
    throw SceneError("--time: expected a Slurm time limit such as 4:00:00, 90 or 1-12:00 (got '" +
                     t + "')");
}
} // namespace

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
      ->check(positive_count("runs"));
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
  return {camp, [co] {
            check_slurm_time(co->time);
            return couette_campaign(*co);
          }};
}

} // namespace couette::app
