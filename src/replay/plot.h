#pragma once
// PNG plots through tools/plot-*.py (python3-matplotlib), so the flight binary stays static and
// free of any plotting code: `deckhand replay --plot DIR` (plot-poses.py on the pose CSV) and
// `deckhand sim --plot DIR` (plot-sim.py on the per-cycle CSV).
//
// A script is found through its environment variable ($DECKHAND_PLOT_SCRIPT for plot-poses.py,
// $DECKHAND_PLOT_SIM_SCRIPT for plot-sim.py), else next to the executable (NAME or
// ../share/deckhand/NAME), else in the source tree it was built from. The interpreter is
// $DECKHAND_PYTHON, else Debian's /usr/bin/python3 (where python3-matplotlib installs), else
// python3 on PATH. Free functions; reentrant, but they fork a child: call them off the
// real-time path only.
#include <optional>
#include <string>
#include <vector>

namespace deckhand::replay {

struct PlotScript {
  const char* name;     // file name in tools/
  const char* env_var;  // names the script to run instead of searching
};
inline constexpr PlotScript kPlotPosesScript{"plot-poses.py", "DECKHAND_PLOT_SCRIPT"};
inline constexpr PlotScript kPlotSimScript{"plot-sim.py", "DECKHAND_PLOT_SIM_SCRIPT"};

// The script that would run, or nullopt (with the places searched in *why).
std::optional<std::string> find_plot_script(const PlotScript& script, std::string* why);
// plot-poses.py's (what `deckhand replay` checks before its run).
std::optional<std::string> find_plot_script(std::string* why);

// nullopt when the interpreter runs and imports matplotlib, else one line saying which is
// missing and what to install. Costs the import (a fraction of a second): for checking before
// a long run rather than failing after it.
std::optional<std::string> check_plot_python();

// Runs the script with args. nullopt on success, else one line saying what failed (script
// missing, python3 missing, matplotlib missing, the script's own last line).
std::optional<std::string> run_plot_script(const PlotScript& script,
                                           const std::vector<std::string>& args);

// Writes DIR/position.png and DIR/attitude.png; truth_csv may be empty.
std::optional<std::string> plot_poses(const std::string& poses_csv, const std::string& truth_csv,
                                      const std::string& out_dir);

}  // namespace deckhand::replay
