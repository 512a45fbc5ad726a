#pragma once
// `couette converge`: the speed-against-error front. Every combination of the --vary lists runs
// from the same starting state (a collision scene's own start; a couette scene's --from
// checkpoint), its cost is timed and its error measured against the closed forms (collision)
// or against the most accurate variant, in units of the run-to-run scatter (couette).
// Writes DIR/converge.csv, DIR/converge.json and DIR/converge.png.
#include <string>
#include <vector>

namespace couette::app {

struct ConvergeOptions {
  std::string scene_path;
  std::string from;              // couette: checkpoint every variant starts from (required)
  std::vector<std::string> vary; // "section.key=a,b,c", repeatable: the cross product runs
  std::vector<std::string> sets; // applied to every variant before its own values
  std::string out;
  int batches = 4; // couette: batch means over the measurement for the scatter
  bool quiet = false;
};

// Exit code: 0 when every variant ran or was refused by the scene gate (past a stability
// limit), 3 when one blew up (the others still run and are reported), 2 on bad input.
int couette_converge(const ConvergeOptions&);
// Draws PNG again from a converge.json, with the defaults marked as they are now; throws
// SceneError (exit 2) for a file that is not one.
int couette_converge_replot(const std::string& json_path, const std::string& png);

} // namespace couette::app
