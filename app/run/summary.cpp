#include "app/run/summary.hpp"

#include <cstdio>
#include <string>
#include <string_view>

#include "app/run/interrupt.hpp"
#include "sim/atomic_file.hpp"
#include "sim/checkpoint.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace couette::app {

json base_summary(const Scene& s, const World& w, double wall_seconds, std::uint64_t steps) {
  json j;
  j["scene"] = s.source;
  j["type"] = s.type();
  j["n_grains"] = w.grains().n_free;
  j["n_wall_grains"] = w.grains().size() - w.grains().n_free;
  j["steps"] = steps;
  j["sim_time"] = w.time();
  j["dt"] = w.dt();
  j["dt_over_tc"] = w.dt() / w.smallest_contact_time();
  j["integrator"] = to_string(w.config().integrator);
  j["wall_seconds"] = wall_seconds;
  j["particle_steps_per_second"] =
      wall_seconds > 0 ? static_cast<double>(w.grains().n_free) * steps / wall_seconds : 0.0;
  j["max_overlap"] = w.max_overlap_seen();
  j["neighbour_rebuilds"] = w.rebuilds();
  j["status"] = "ok";
  return j;
}

void write_json(const fs::path& path, const json& j) {
  write_file_atomic(path.string(), j.dump(2) + "\n");
}

void write_summary(const fs::path& out, const json& j) { write_json(out / "summary.json", j); }

namespace {

int interrupted(const Interrupted& e, StoppedStage& st) {
  const fs::path ck = st.out / "checkpoint.ckpt";
  std::string at;
  if (st.step) at = " at step " + std::to_string(*st.step);
  if (st.preparing) at += " during the preparation";
  std::string hint;
  if (st.resume_with && std::string_view(st.resume_with) == "sweep")
    hint = " (continue with the same couette sweep command: it resumes this speed)";
  else if (st.resume_with)
    hint = std::string(" (continue with: couette ") + st.resume_with + " --resume " +
           st.out.string() + ")";
  std::fprintf(stderr, "couette: %s%s; state saved in %s%s\n", e.what(), at.c_str(), ck.c_str(),
               hint.c_str());
  st.summary["status"] = "interrupted";
  st.summary["signal"] = e.signal;
  st.summary["checkpoint"] = ck.string();
  if (st.preparing) st.summary["phase"] = "preparation";
  write_summary(st.out, st.summary);
  return e.exit_code();
}

int blew_up(const BlowUp& b, StoppedStage& st) {
  std::fprintf(stderr, "couette: %s%s\n", b.what(), st.preparing ? " (during preparation)" : "");
  st.summary["status"] = b.what();
  st.summary["blow_up"] = {{"step", b.step}, {"grain", b.grain}, {"value", b.value}};
  // The stage's driver saved the last good state; a blow-up while writing it leaves none.
  if (fs::exists(st.out / "last_good.ckpt"))
    st.summary["blow_up"]["last_good_checkpoint"] = (st.out / "last_good.ckpt").string();
  if (st.preparing) st.summary["phase"] = "preparation";
  write_summary(st.out, st.summary);
  return kExitBlowUp;
}

int bad_input(const char* what) {
  std::fprintf(stderr, "couette: %s\n", what);
  return kExitBadInput;
}

} // namespace

int fail(std::exception_ptr e, StoppedStage* stage) {
  try {
    std::rethrow_exception(e);
  } catch (const Interrupted& i) {
    if (stage) return interrupted(i, *stage);
    std::fprintf(stderr, "couette: %s\n", i.what());
    return i.exit_code();
  } catch (const BlowUp& b) {
    if (stage) return blew_up(b, *stage);
    std::fprintf(stderr, "couette: %s\n", b.what());
    return kExitBlowUp;
  } catch (const CheckpointError& x) { return bad_input(x.what()); } catch (const OutputError& x) {
    return bad_input(x.what());
  } catch (const fs::filesystem_error& x) {
    std::fprintf(stderr, "couette: %s: %s\n", x.path1().c_str(), x.code().message().c_str());
    return kExitBadInput;
  } catch (const SceneError& x) { return bad_input(x.what()); } catch (const std::exception& x) {
    std::fprintf(stderr, "couette: error: %s\n", x.what());
    return 1;
  }
}

} // namespace couette::app
