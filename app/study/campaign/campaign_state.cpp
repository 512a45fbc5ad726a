#include "app/study/campaign/campaign_state.hpp"

#include <csignal>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>

#include <unistd.h>

#include "sim/checkpoint.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace couette::app {

std::vector<std::vector<CampaignRun>> campaign_runs(const Campaign& c, const fs::path& out) {
  std::vector<std::vector<CampaignRun>> chains;
  for (std::size_t i = 0; i < c.chains.size(); ++i) {
    std::vector<CampaignRun> runs;
    for (std::size_t k = 0; k < c.chains[i].V.size(); ++k) {
      CampaignRun r;
      r.chain = i;
      r.index = k;
      r.V = c.chains[i].V[k];
      r.id = c.chains[i].name + "/" + run_folder(r.V);
      r.dir = out / c.chains[i].name / run_folder(r.V);
      if (k > 0) r.prev = runs.back().dir;
      runs.push_back(r);
    }
    chains.push_back(std::move(runs));
  }
  return chains;
}

const char* to_string(RunState s) {
  switch (s) {
    case RunState::Done: return "done";
    case RunState::Failed: return "failed";
    case RunState::Running: return "running";
    case RunState::Interrupted: return "interrupted";
    case RunState::Submitted: return "queued (slurm)";
    case RunState::Waiting: return "waiting";
  }
  return "?";
}

json read_json_or_null(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return nullptr;
  try {
    return json::parse(in);
  } catch (const std::exception&) { return nullptr; }
}

std::string final_state_problem(const fs::path& dir) {
  const fs::path f = dir / "final.ckpt";
  std::error_code ec;
  const auto size = fs::file_size(f, ec);
  if (ec) return f.string() + ": missing";
  const auto mtime = fs::last_write_time(f, ec);
  // A status line reads every run each few seconds: a file once loaded is not loaded again
  // while its size and time stay.
  static std::map<std::string, std::pair<std::uintmax_t, fs::file_time_type>> good;
  const auto it = good.find(f.string());
  if (it != good.end() && it->second == std::pair{size, mtime}) return "";
  try {
    CheckpointIO::load(f.string());
  } catch (const CheckpointError& e) { return e.what(); }
  good[f.string()] = {size, mtime};
  return "";
}

// Its successor starts from final.ckpt: a summary that says ok beside a truncated or damaged
// final state is not a complete run (issue 20: its successor failed while the status said
// "0 failed").
bool run_complete(const fs::path& dir) {
  const json s = read_json_or_null(dir / "summary.json");
  return s.is_object() && s.value("status", "") == "ok" && s.contains("checkpoint") &&
         final_state_problem(dir).empty();
}

std::string last_line(const fs::path& p) {
  std::ifstream in(p, std::ios::binary | std::ios::ate);
  if (!in) return "";
  const std::streamoff size = in.tellg();
  const std::streamoff n = std::min<std::streamoff>(size, 4096);
  std::string tail(static_cast<std::size_t>(n), '\0');
  in.seekg(size - n);
  in.read(tail.data(), n);
  // Progress on a terminal rewrites its line with '\r'; either ends a line here.
  for (char& ch : tail)
    if (ch == '\r') ch = '\n';
  while (!tail.empty() && tail.back() == '\n') tail.pop_back();
  const auto nl = tail.rfind('\n');
  return nl == std::string::npos ? tail : tail.substr(nl + 1);
}

namespace {

std::string hostname() {
  char h[256] = {};
  ::gethostname(h, sizeof h - 1);
  return h;
}

// Slurm's view of a job: "RUNNING", "PENDING", ... or "" when squeue is not there or the job
// has left the queue.
std::string squeue_state(const std::string& job) {
  if (job.empty() || job.find_first_not_of("0123456789") != std::string::npos) return "";
  const std::string cmd = "squeue -h -j " + job + " -o %T 2>/dev/null";
  std::unique_ptr<FILE, int (*)(FILE*)> p(::popen(cmd.c_str(), "r"), ::pclose);
  if (!p) return "";
  char buf[64] = {};
  if (!std::fgets(buf, sizeof buf, p.get())) return "";
  std::string s(buf);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

} // namespace

RunStatus run_status(const CampaignRun& r) {
  RunStatus st;
  st.summary = read_json_or_null(r.dir / "summary.json");
  if (run_complete(r.dir)) {
    st.state = RunState::Done;
    return st;
  }
  const json started = read_json_or_null(r.dir / "started.json");
  const json submitted = read_json_or_null(r.dir / "submitted.json");
  const std::string job = submitted.is_object() ? submitted.value("job", "") : "";
  const bool interrupted =
      st.summary.is_object() && st.summary.value("status", "") == "interrupted";
  if (st.summary.is_object() && st.summary.value("status", "") == "ok") {
    st.state = RunState::Failed; // finished, but what it leaves its successor cannot be read
    st.detail = final_state_problem(r.dir);
    return st;
  }
  if (st.summary.is_object() && st.summary.value("status", "ok") != "ok" && !interrupted &&
      !started.is_object()) {
    st.state = RunState::Failed;
    st.detail = st.summary.value("status", "");
    return st;
  }
  if (started.is_object()) {
    bool alive = false;
    if (started.value("mode", "") == "slurm")
      alive = squeue_state(started.value("job", "")) == "RUNNING";
    else if (started.value("host", "") == hostname())
      alive = ::kill(started.value("pid", 0), 0) == 0;
    else alive = true; // another machine's local run: trust it
    if (alive) {
      st.state = RunState::Running;
      st.detail = last_line(r.dir / "log.txt");
      return st;
    }
    const bool failed = st.summary.is_object() && !interrupted;
    st.state = failed ? RunState::Failed : RunState::Interrupted;
    st.detail =
        failed ? st.summary.value("status", "") : "stopped before the end; a rerun continues it";
    return st;
  }
  if (!job.empty()) {
    const std::string q = squeue_state(job);
    st.state = RunState::Submitted;
    st.detail = "job " + job + (q.empty() ? "" : " " + q);
    return st;
  }
  st.state = RunState::Waiting;
  return st;
}

} // namespace couette::app
