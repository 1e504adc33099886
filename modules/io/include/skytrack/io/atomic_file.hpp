#pragma once
// Files that a kill cannot leave half written: the text goes to a temporary file beside the target,
// is flushed to the disk (fsync), and is renamed over the target, which POSIX makes atomic. A reader
// sees the old file or the new one, never part of either. For summaries and other whole-file outputs;
// row files (track.csv, the runner's logs) are appended and flushed a row at a time instead.

#include <string>

#include "skytrack/core/result.hpp"

namespace skytrack::io {

// Errors name the path: the folder is not writable, the disk is full, the rename failed. On an error
// the target is unchanged and no temporary file is left.
Status write_file_atomic(const std::string& path, const std::string& text);

}  // namespace skytrack::io
