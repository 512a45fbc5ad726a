// `couette campaign`: local mode (child processes), one run (--one, what children and Slurm
// jobs execute), Slurm submission, --status. The report is in campaign_report.cpp.
#include "app/study/campaign/campaign_command.hpp"

#include <algorithm>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <regex>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "app/study/campaign/campaign_file.hpp"
#include "app/study/campaign/campaign_state.hpp"
#include "app/run/cost_estimate.hpp"
#include "app/run/couette_commands.hpp"
#include "app/run/interrupt.hpp"
#include "sim/checkpoint.hpp"
#include "sim/protocol.hpp"
#include "sim/atomic_file.hpp"
#include "sim/input_file.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace couette::app {

namespace {

using Clock = std::chrono::steady_clock;

std::string hostname() {
  char h[256] = {};
  ::gethostname(h, sizeof h - 1);
  return h;
}

// The exact text of a number on a command line: %.17g round-trips a double.
std::string exact(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

fs::path self_exe() { return fs::read_symlink("/proc/self/exe"); }

fs::path out_dir(const Campaign& c, const CampaignOptions& o) {
  return fs::absolute(o.out.empty() ? fs::path(c.out) : fs::path(o.out));
}

const CampaignRun* find_run(const std::vector<std::vector<CampaignRun>>& chains,
                            const std::string& id) {
  for (const auto& ch : chains)
    for (const auto& r : ch)
      if (r.id == id) return &r;
  return nullptr;
}

// The arguments of the one command every run executes, locally or as a Slurm job.
std::vector<std::string> one_command(const fs::path& file, const fs::path& out,
                                     const std::string& id) {
  return {self_exe().string(),
          "campaign",
          fs::absolute(file).string(),
          "--out",
          out.string(),
          "--one",
          id};
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

// --- one run ---------------------------------------------------------------------------------

// Runs CHAIN/V_x in this process: skipped when complete; needs its predecessor complete; from
// the predecessor's final.ckpt (or a fresh preparation for the first of a chain).
int run_one(const Campaign& c, const fs::path& out, const std::string& id) {
  const auto chains = campaign_runs(c, out);
  const CampaignRun* r = find_run(chains, id);
  if (!r) throw CampaignError(c.source + ": --one " + id + ": no such run (expected CHAIN/V_x)");
  if (run_complete(r->dir)) {
    std::fprintf(stderr, "couette: %s is complete; nothing to do\n", id.c_str());
    return kExitOk;
  }
  if (!r->prev.empty() && !run_complete(r->prev))
    throw CampaignError(c.source + ": " + id + ": its predecessor " + r->prev.string() +
                        " is not complete");
  fs::create_directories(r->dir);
  // An unfinished run's summary (interrupted, or a blow-up being retried) must not look like
  // this attempt's.
  fs::remove(r->dir / "summary.json");
  json started{{"host", hostname()},
               {"pid", static_cast<long>(::getpid())},
               {"mode", std::getenv("SLURM_JOB_ID") ? "slurm" : "local"}};
  if (const char* job = std::getenv("SLURM_JOB_ID")) started["job"] = job;
  write_json(r->dir / "started.json", started);
  const CampaignChain& ch = c.chains[r->chain];
  CouetteOptions o;
  o.scene_path = chain_scene_path(c, ch).string();
  o.sets = ch.sets;
  o.sets.push_back("drive.V_theta=" + exact(r->V));
  if (c.checkpoint_every > 0)
    o.sets.push_back("output.checkpoint_every=" + std::to_string(c.checkpoint_every));
  o.out = r->dir.string();
  o.until_steady = true;
  o.print_summary = false;
  o.force = true; // the campaign's cost was checked where it started (or was submitted)
  if (!r->prev.empty()) o.from = (r->prev / "final.ckpt").string();
  // An interrupted run continues from its periodic checkpoint (`couette run --resume`, bit for
  // bit); one that cannot be read starts over (deterministic too, only slower).
  if (fs::exists(r->dir / "checkpoint.ckpt")) {
    CouetteOptions ro;
    ro.resume = r->dir.string();
    ro.print_summary = false;
    std::fprintf(stderr, "couette: campaign run %s continues from %s\n", id.c_str(),
                 (r->dir / "checkpoint.ckpt").string().c_str());
    try {
      return couette_resume(ro);
    } catch (const CheckpointError& e) {
      std::fprintf(stderr, "couette: %s; starting the run over\n", e.what());
      fs::remove(r->dir / "checkpoint.ckpt");
    }
  }
  std::fprintf(stderr, "couette: campaign run %s (%s)\n", id.c_str(),
               o.from.empty() ? "preparing first" : ("from " + o.from).c_str());
  return couette_run(o);
}

// --- status ----------------------------------------------------------------------------------

struct Tally {
  int done = 0, running = 0, queued = 0, failed = 0;
};

// Wall seconds a run will take, from the measured rates: simulated time per wall second of the
// chain's completed runs (or the campaign's, scaled by the number of grains), times the
// simulated time the run needs (its wall travel over V).
struct RateModel {
  double sim_per_wall = 0; // of this chain, 0 when nothing finished in it
  double pss = 0;          // particle-steps per second over the campaign's completed runs
};

double travel_needed(const Campaign& c, const CampaignRun& r) {
  const Scene s = chain_scene(c, c.chains[r.chain], r.V);
  return s.num("steady.transient_travel") + s.num("steady.measure_travel");
}

double estimate_seconds(const Campaign& c, const CampaignRun& r, const RateModel& m, double dt,
                        double n) {
  const double t = travel_needed(c, r) / r.V;
  if (m.sim_per_wall > 0) return t / m.sim_per_wall;
  if (m.pss > 0 && dt > 0 && n > 0) return t / dt * n / m.pss;
  return NAN;
}

// The "left 3m20s" of a run's last progress line, in seconds.
double left_in(const std::string& line) {
  static const std::regex re(R"(left (?:(\d+)h)?(?:(\d+)m)?(?:(\d+)s)?)");
  std::smatch m;
  if (!std::regex_search(line, m, re) || m.length(0) <= 5) return NAN;
  auto g = [&](int i) { return m[i].matched ? std::stod(m[i].str()) : 0.0; };
  return 3600 * g(1) + 60 * g(2) + g(3);
}

// One line per run and a total with the time left; returns the tally.
Tally print_status(const Campaign& c, const fs::path& out, int parallel, FILE* f, bool per_run) {
  const auto chains = campaign_runs(c, out);
  Tally t;
  double pss_sum = 0, any_dt = 0;
  int pss_n = 0;
  std::vector<std::vector<RunStatus>> st;
  for (const auto& ch : chains) {
    st.emplace_back();
    for (const auto& r : ch) {
      st.back().push_back(run_status(r));
      const json& s = st.back().back().summary;
      if (st.back().back().state == RunState::Done &&
          s.value("particle_steps_per_second", 0.0) > 0) {
        pss_sum += s["particle_steps_per_second"].get<double>();
        ++pss_n;
        any_dt = s.value("dt", 0.0); // the same material and dt/tc give the same dt elsewhere
      }
    }
  }
  double longest = 0, total = 0;
  bool unknown = false;
  for (std::size_t i = 0; i < chains.size(); ++i) {
    RateModel m;
    m.pss = pss_n ? pss_sum / pss_n : 0;
    double sim = 0, wall = 0, dt = any_dt;
    const double n =
        static_cast<double>(chain_scene(c, c.chains[i], chains[i][0].V).integer("cell.n"));
    for (std::size_t k = 0; k < chains[i].size(); ++k) {
      const json& s = st[i][k].summary;
      if (st[i][k].state != RunState::Done) continue;
      dt = s.value("dt", 0.0);
      sim += s.value("steps", 0.0) * dt;
      wall += s.value("wall_seconds", 0.0);
    }
    if (wall > 0) m.sim_per_wall = sim / wall;
    double left = 0;
    for (std::size_t k = 0; k < chains[i].size(); ++k) {
      const auto& r = chains[i][k];
      const auto& s = st[i][k];
      switch (s.state) {
        case RunState::Done: ++t.done; break;
        case RunState::Failed: ++t.failed; break;
        case RunState::Running: ++t.running; break;
        default: ++t.queued; break;
      }
      double e = 0;
      if (s.state == RunState::Running) e = left_in(s.detail);
      else if (s.state != RunState::Done && s.state != RunState::Failed)
        e = estimate_seconds(c, r, m, dt, n);
      if (std::isfinite(e)) left += e;
      else unknown = true;
      if (!per_run || !f) continue;
      std::string extra = s.detail;
      if (s.state == RunState::Done)
        extra = "S " + exact(s.summary.value("S", NAN)).substr(0, 6) + ", wall " +
                hms(s.summary.value("wall_seconds", NAN));
      std::fprintf(f, "  %-16s %-14s %s\n", r.id.c_str(), to_string(s.state), extra.c_str());
    }
    longest = std::max(longest, left);
    total += left;
  }
  if (!f) return t;
  const double eta = std::max(longest, total / std::max(1, parallel));
  const bool nothing_known = unknown && eta == 0;
  std::fprintf(f, "campaign %s: %d done, %d running, %d queued, %d failed; left %s%s\n",
               c.name.c_str(), t.done, t.running, t.queued, t.failed,
               nothing_known ? "? (no rate measured yet)" : hms(eta).c_str(),
               unknown && !nothing_known ? " + runs not yet measured" : "");
  std::fflush(f);
  return t;
}

// --- local mode --------------------------------------------------------------------------------

// A child process of this binary running one run, its output into the run's log.txt. It dies
// with the campaign (PR_SET_PDEATHSIG), so a killed campaign leaves no orphan writing files.
pid_t spawn_run(const std::vector<std::string>& args, const fs::path& log) {
  fs::create_directories(log.parent_path());
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid > 0) {
    ::setpgid(pid, pid); // as the child does, whichever runs first
    return pid;
  }
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(127);
  // Its own process group: a Ctrl-C at the terminal reaches the campaign alone, which passes
  // it on once (a second signal would make the child quit without saving).
  ::setpgid(0, 0);
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd >= 0) {
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::close(fd);
  }
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  ::execv(argv[0], argv.data());
  ::_exit(127);
}

int jobs_for(const CampaignOptions& o) {
  if (o.jobs > 0) return o.jobs;
  cpu_set_t set;
  if (::sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1u, std::thread::hardware_concurrency());
}

// Holds DIR/.campaign.lock for the life of the process: two campaigns writing one folder would
// run the same runs twice.
int lock_out(const fs::path& out) {
  create_output_folder(out.string()); // a file named as --out: said so, in one line
  const int fd = ::open((out / ".campaign.lock").c_str(), O_RDWR | O_CREAT, 0644);
  if (fd < 0 || ::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const long holder = fd < 0 ? 0 : lock_holder(fd);
    throw CampaignError(out.string() + ": the folder is in use by " +
                        (holder > 0 ? "pid " + std::to_string(holder) : "another process") +
                        " (another campaign is running in this folder)");
  }
  return fd;
}

// Passes the campaign's signal to every running child (each saves its checkpoint and writes
// "interrupted"), then waits for all of them. Returns how many were still running.
int stop_children(std::map<pid_t, std::size_t>& running,
                  const std::vector<std::vector<CampaignRun>>& chains,
                  const std::vector<std::size_t>& next, int sig) {
  const int n = static_cast<int>(running.size());
  for (const auto& [pid, chain] : running) ::kill(pid, sig);
  for (const auto& [pid, chain] : running) {
    int wstatus = 0;
    while (::waitpid(pid, &wstatus, 0) < 0 && errno == EINTR) {}
    const int code = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : 128 + WTERMSIG(wstatus);
    std::fprintf(stderr, "couette: campaign run %s stopped (exit %d)\n",
                 chains[chain][next[chain]].id.c_str(), code);
  }
  running.clear();
  return n;
}

// DIR/campaign.json: how the last local campaign in DIR ended, with its tally.
void write_campaign_state(const fs::path& out, const std::string& status, int sig, const Tally& t) {
  json j{{"status", status},
         {"done", t.done},
         {"failed", t.failed},
         {"interrupted_or_queued", t.queued + t.running}};
  if (sig) j["signal"] = sig;
  write_json(out / "campaign.json", j);
}

int run_local(const Campaign& c, const CampaignOptions& o, const fs::path& out) {
  const int lock = lock_out(out);
  const int jobs = jobs_for(o);
  const auto chains = campaign_runs(c, out);
  std::vector<std::size_t> next(chains.size(), 0); // first run of each chain not yet done here
  std::vector<bool> stopped(chains.size(), false);
  std::map<pid_t, std::size_t> running; // pid -> chain
  int code = kExitOk;
  const fs::path file = fs::absolute(c.source);
  if (!o.quiet)
    std::fprintf(stderr, "couette: campaign %s: %zu chains, up to %d runs at once, into %s\n",
                 c.name.c_str(), chains.size(), jobs, out.string().c_str());
  auto last_print = Clock::now() - std::chrono::hours(1);
  for (;;) {
    if (const int sig = interrupt_signal()) {
      const int stopped_code = stop_children(running, chains, next, sig);
      if (!o.quiet) print_status(c, out, jobs, stderr, true);
      write_campaign_state(out, "interrupted", sig, print_status(c, out, jobs, nullptr, false));
      ::close(lock);
      std::fprintf(stderr,
                   "couette: campaign %s %s; each run saved its checkpoint, and the same command "
                   "again continues them%s\n",
                   c.name.c_str(), Interrupted(sig).what(),
                   stopped_code ? "" : " (every run had finished)");
      return 128 + sig;
    }
    for (std::size_t i = 0; i < chains.size() && static_cast<int>(running.size()) < jobs; ++i) {
      if (stopped[i] ||
          std::any_of(running.begin(), running.end(), [&](const auto& p) { return p.second == i; }))
        continue;
      while (next[i] < chains[i].size() && run_complete(chains[i][next[i]].dir)) ++next[i];
      if (next[i] == chains[i].size()) continue;
      const CampaignRun& r = chains[i][next[i]];
      running[spawn_run(one_command(file, out, r.id), r.dir / "log.txt")] = i;
    }
    if (running.empty()) break;
    int wstatus = 0;
    const pid_t pid = ::waitpid(-1, &wstatus, WNOHANG);
    if (pid > 0 && running.count(pid)) {
      const std::size_t i = running[pid];
      running.erase(pid);
      const CampaignRun& r = chains[i][next[i]];
      if (WIFEXITED(wstatus) && WEXITSTATUS(wstatus) == 0 && run_complete(r.dir)) {
        ++next[i];
      } else {
        stopped[i] = true;
        code = WIFEXITED(wstatus) && WEXITSTATUS(wstatus) != 0 ? WEXITSTATUS(wstatus) : 1;
        std::fprintf(stderr, "couette: campaign run %s failed (see %s): its chain stops here\n",
                     r.id.c_str(), (r.dir / "log.txt").string().c_str());
      }
      continue;
    }
    const double every = ::isatty(2) ? 5 : 30;
    if (!o.quiet && std::chrono::duration<double>(Clock::now() - last_print).count() >= every) {
      print_status(c, out, jobs, stderr, true);
      last_print = Clock::now();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  const Tally t = print_status(c, out, jobs, o.quiet ? nullptr : stderr, true);
  write_campaign_state(out, t.failed || code != kExitOk ? "failed" : "ok", 0, t);
  const int rep = write_campaign_report(file, out, o.quiet);
  ::close(lock);
  return code != kExitOk ? code : rep;
}

// The whole campaign's cost: each chain prepares once, then shears at each of its speeds.
void check_campaign_cost(const Campaign& c, const CampaignOptions& o, const fs::path& out) {
  CostEstimate all;
  all.what = c.source;
  for (const auto& ch : campaign_runs(c, out)) {
    double steps = 0, grains = 0;
    for (const auto& r : ch) {
      if (run_complete(r.dir)) continue;
      const Scene s = chain_scene(c, c.chains[r.chain], r.V);
      const CostEstimate e = estimate_couette(s, r.prev.empty(), true);
      steps += e.steps();
      grains = e.stages.back().grains;
      all.dt = e.dt;
      if (all.key_to_change.empty() || e.particle_steps() > all.particle_steps())
        all.key_to_change = e.key_to_change;
    }
    if (steps > 0) all.stages.push_back({"chain " + c.chains[ch[0].chain].name, steps, grains});
  }
  if (all.stages.empty()) return;
  const std::string line = check_cost(all, o.force, o.quiet);
  if (!line.empty()) std::fprintf(stderr, "%s\n", line.c_str());
}

// --dry-run without --slurm: what the local mode would do, in order, and nothing done.
int print_local_plan(const Campaign& c, const CampaignOptions& o, const fs::path& out) {
  const fs::path file = fs::absolute(c.source);
  int todo = 0;
  std::printf("campaign %s into %s, up to %d runs at once; each chain in order:\n", c.name.c_str(),
              out.string().c_str(), jobs_for(o));
  for (const auto& ch : campaign_runs(c, out))
    for (const auto& r : ch) {
      const RunStatus st = run_status(r);
      if (st.state == RunState::Done) {
        std::printf("  %-16s done\n", r.id.c_str());
        continue;
      }
      ++todo;
      std::string cmd;
      for (const auto& a : one_command(file, out, r.id)) cmd += (cmd.empty() ? "" : " ") + a;
      std::printf("  %-16s %-12s would run: %s\n", r.id.c_str(), to_string(st.state), cmd.c_str());
    }
  std::printf("%d runs to do; nothing was run (--dry-run)\n", todo);
  return kExitOk;
}

// --- Slurm -------------------------------------------------------------------------------------

std::string run_command_output(const std::string& cmd, int& status) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) {
    status = -1;
    return out;
  }
  char buf[256];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  status = ::pclose(p);
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

// One job script per run: the same command as the local mode's child, its output into the
// run's log.txt.
std::string job_script(const Campaign& c, const CampaignOptions& o, const fs::path& out,
                       const CampaignRun& r) {
  const SlurmDefaults& s = c.slurm;
  std::ostringstream js;
  js << "#!/bin/bash\n";
  js << "#SBATCH --job-name=couette-" << c.name << "-" << c.chains[r.chain].name << "-"
     << run_folder(r.V) << "\n";
  js << "#SBATCH --output=" << (r.dir / "log.txt").string() << "\n";
  js << "#SBATCH --open-mode=append\n";
  js << "#SBATCH --ntasks=1\n";
  js << "#SBATCH --cpus-per-task=" << s.cpus_per_task << "\n";
  js << "#SBATCH --time=" << (o.time.empty() ? s.time : o.time) << "\n";
  const std::string part = o.partition.empty() ? s.partition : o.partition;
  if (!part.empty()) js << "#SBATCH --partition=" << part << "\n";
  for (const auto& e : s.extra) js << "#SBATCH " << e << "\n";
  for (const auto& e : o.sbatch) js << "#SBATCH " << e << "\n";
  js << "set -e\n";
  js << "exec";
  for (const auto& a : one_command(fs::absolute(c.source), out, r.id)) js << ' ' << shell_quote(a);
  js << "\n";
  return js.str();
}

int run_slurm(const Campaign& c, const CampaignOptions& o, const fs::path& out) {
  const auto chains = campaign_runs(c, out);
  const fs::path scripts = out / "slurm";
  fs::create_directories(scripts);
  int submitted = 0;
  for (const auto& ch : chains) {
    std::string prev_job;
    bool resubmitted = false; // a run of this chain was submitted anew by this command
    for (const auto& r : ch) {
      const RunStatus st = run_status(r);
      if (st.state == RunState::Done) continue;
      const json sub = read_json_or_null(r.dir / "submitted.json");
      const std::string old_job = sub.is_object() ? sub.value("job", "") : "";
      if ((st.state == RunState::Running || st.state == RunState::Submitted) && !old_job.empty()) {
        if (!resubmitted) {
          // Already in Slurm's hands: chain the rest after it.
          prev_job = old_job;
          continue;
        }
        // It waits on a job that failed or was interrupted (its afterok can never hold): it
        // goes, and comes back after the new submission.
        int status = 0;
        if (!o.dry_run) run_command_output("scancel " + old_job + " 2>&1", status);
      }
      fs::create_directories(r.dir);
      const fs::path script =
          scripts / (c.chains[r.chain].name + "_" + run_folder(r.V) + ".sbatch");
      write_file_atomic(script.string(), job_script(c, o, out, r));
      std::ostringstream line;
      line << "sbatch --parsable";
      if (!prev_job.empty()) line << " --dependency=afterok:" << prev_job;
      line << ' ' << shell_quote(script.string());
      const std::string cmd = line.str();
      if (o.dry_run) {
        std::printf("%s\n", cmd.c_str());
        resubmitted = true;
        prev_job = "$JOB_" + std::to_string(submitted);
        ++submitted;
        continue;
      }
      int status = 0;
      const std::string id = run_command_output(cmd + " 2>&1", status);
      const std::string job = id.substr(0, id.find(';')); // --parsable: "jobid[;cluster]"
      if (status != 0 || job.empty() || job.find_first_not_of("0123456789") != std::string::npos)
        throw CampaignError("sbatch failed for " + r.id + ": " + id);
      write_json(r.dir / "submitted.json",
                 json{{"job", job}, {"script", script.string()}, {"after", prev_job}});
      if (!o.quiet)
        std::fprintf(stderr, "couette: %s: job %s%s\n", r.id.c_str(), job.c_str(),
                     prev_job.empty() ? "" : (" after " + prev_job).c_str());
      prev_job = job;
      resubmitted = true;
      ++submitted;
    }
  }
  if (!o.quiet)
    std::fprintf(stderr,
                 "couette: %s %d jobs (scripts in %s); `couette campaign %s --out %s --status` "
                 "follows them, --report draws the figures\n",
                 o.dry_run ? "would submit" : "submitted", submitted, scripts.string().c_str(),
                 c.source.c_str(), out.string().c_str());
  return kExitOk;
}

} // namespace

int couette_campaign(const CampaignOptions& o) {
  const Campaign c = load_campaign(o.file);
  check_campaign_scenes(c);
  const fs::path out = out_dir(c, o);
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec)) // said before the cost, in one line
    throw CampaignError(not_a_folder(out.string(), "folder") + " (an output folder is expected)");
  if (!o.one.empty()) {
    install_interrupt_handlers();
    return run_one(c, out, o.one);
  }
  if (o.status) {
    const Tally t = print_status(c, out, jobs_for(o), stdout, true);
    return t.failed ? 1 : kExitOk;
  }
  if (o.report) return write_campaign_report(fs::absolute(o.file), out, o.quiet);
  check_campaign_cost(c, o, out);
  if (o.slurm) return run_slurm(c, o, out);
  if (o.dry_run) return print_local_plan(c, o, out);
  // The campaign passes SIGINT and SIGTERM on to its runs and waits for them (run_local); a
  // run (--one, a child or a Slurm job at its time limit) saves its checkpoint.
  install_interrupt_handlers();
  return run_local(c, o, out);
}

} // namespace couette::app
