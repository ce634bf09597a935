#pragma once
// `deckhand replay --plot DIR`: runs tools/plot-poses.py (python3-matplotlib) on the pose CSV,
// so the flight binary stays static and free of any plotting code.
//
// The script is found through $DECKHAND_PLOT_SCRIPT, else next to the executable
// (plot-poses.py or ../share/deckhand/plot-poses.py), else in the source tree it was built
// from. The interpreter is $DECKHAND_PYTHON, else Debian's /usr/bin/python3 (where
// python3-matplotlib installs), else python3 on PATH. Free functions; reentrant, but they
// fork a child: call them off the real-time path only.
#include <optional>
#include <string>

namespace deckhand::replay {

// The script that would run, or nullopt (with the places searched in *why).
std::optional<std::string> find_plot_script(std::string* why);

// Writes DIR/position.png and DIR/attitude.png; truth_csv may be empty. nullopt on success,
// else one line saying what failed (script missing, python3 missing, matplotlib missing, the
// script's own message).
std::optional<std::string> plot_poses(const std::string& poses_csv, const std::string& truth_csv,
                                      const std::string& out_dir);

}  // namespace deckhand::replay
