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
// Which options each mode reads: one given where its mode does not run would be ignored
// (issue 20: --report --one ran the run, --partition without --slurm did nothing).
void check_campaign_modes(const CLI::App& camp) {
  const auto given = [&](const char* name) { return camp.get_option(name)->count() > 0; };
  std::string mode;
  for (const char* m : {"--status", "--report", "--one", "--slurm"}) {
    if (!given(m)) continue;
    if (!mode.empty())
      throw SceneError(std::string(m) + ": not with " + mode + " (one mode at once)");
    mode = m;
  }
  for (const char* o : {"--partition", "--time", "--sbatch"})
    if (given(o) && mode != "--slurm") throw SceneError(std::string(o) + ": only with --slurm");
  // --status reads --jobs too (how many runs it shows as running at once).
  if (given("--jobs") && mode != "" && mode != "--status")
    throw SceneError("--jobs: not with " + mode + " (it is the number of runs at once here)");
  for (const char* o : {"--dry-run", "--force"})
    if (given(o) && (mode == "--status" || mode == "--report" || mode == "--one"))
      throw SceneError(std::string(o) + ": not with " + mode);
}

} // namespace

Command add_campaign_command(CLI::App& app) {
  auto options = std::make_shared<CampaignOptions>();
  auto* camp = app.add_subcommand("campaign",
                                  "couette: every chain of a campaign file (scenes x wall speeds), "
                                  "resumable, here or on Slurm; DIR/report/ at the end");
  camp->add_option("file", options->file, "campaign file (TOML), e.g. assets/campaigns/quick.toml")
      ->required();
  add_out_option(camp, options->out, "output folder (default: the campaign's campaign.out)");
  add_force_flag(camp, options->force);
  camp->add_option("--jobs", options->jobs,
                   "runs at once on this machine (default: the cores available)")
      ->transform(whole_number<int>())
      ->check(positive_count("runs"));
  camp->add_flag("--status", options->status,
                 "print the state of every run (whichever mode ran it) and exit");
  camp->add_flag("--report", options->report,
                 "(re)write DIR/report/ from the runs done so far and exit");
  camp->add_flag(
      "--slurm", options->slurm,
      "submit one Slurm job per run, chained with --dependency=afterok, instead of running here");
  camp->add_flag("--dry-run", options->dry_run,
                 "with --slurm: write the job scripts and print the sbatch commands only; "
                 "alone: print what would run, in order, and run nothing");
  camp->add_option("--partition", options->partition,
                   "with --slurm: partition (default: the campaign's slurm.partition)");
  camp->add_option("--time", options->time,
                   "with --slurm: time limit of each job, HH:MM:SS (default: slurm.time)");
  camp->add_option("--sbatch", options->sbatch,
                   "with --slurm: a further sbatch option for every job, e.g. --sbatch=--account=X "
                   "(repeatable)");
  camp->add_option("--one", options->one,
                   "run only CHAIN/V_x (what each local child and each Slurm job executes)")
      ->check(CLI::Validator(
          [](std::string& v) {
            return v.empty() ? std::string("an empty run name (expected CHAIN/V_x)")
                             : std::string();
          },
          "CHAIN/V_x"));
  camp->add_flag("--quiet", options->quiet, "print nothing but errors");
  return {camp, [options, camp] {
            check_campaign_modes(*camp);
            check_slurm_time(options->time);
            return couette_campaign(*options);
          }};
}

} // namespace couette::app
