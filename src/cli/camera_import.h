#pragma once
// `deckhand camera import`: OpenCV calibration (cv::FileStorage YAML/XML) to a camera file.
// Lives in its own file (cmd_camera_import.cpp); cmd_camera.cpp owns the `camera` command.
#include <CLI/CLI.hpp>

#include "cli/command_registry.h"

namespace deckhand::cli {

// Adds the `import` subcommand to `camera_cmd`; the returned function runs it when selected.
CommandMain add_camera_import(CLI::App& camera_cmd);

}  // namespace deckhand::cli
