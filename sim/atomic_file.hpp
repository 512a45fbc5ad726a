#pragma once
// The one writer of every file that must survive a crash (checkpoints, summary.json, profiles):
// a temporary file beside it, written and fsynced, renamed over the target, and the folder
// fsynced, so that a kill or a power cut leaves either the old file or the new one, whole.
#include <stdexcept>
#include <string>

namespace couette {

// A file that cannot be written (no space, read-only, folder gone, name too long): the message
// names the file and the system's reason in one line.
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Creates the parent folders. Throws OutputError; the previous file, if any, is left intact.
void write_file_atomic(const std::string& path, const std::string& bytes);

} // namespace couette
