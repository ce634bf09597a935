#pragma once
// Whole-file output for the CLI's commands (artwork, camera files, simulation CSVs): a reader
// never sees a half-written file, and a failed or interrupted write leaves whatever was at the
// path before. Free function; reentrant for different paths.
#include <string>
#include <string_view>

namespace deckhand::cli {

// Writes text to PATH.partial, flushes it to the disk and renames it onto path (through a
// symlink, onto the file it points at). A path that is a device or FIFO (/dev/stdout) is written
// in place. Throws std::runtime_error naming the path and strerror; PATH.partial is removed on
// failure.
void write_file_atomically(const std::string& path, std::string_view text);

}  // namespace deckhand::cli
