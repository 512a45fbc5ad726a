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

// Creates the parent folders (but not a guarded folder that has vanished, see below). Throws
// OutputError; the previous file, if any, is left intact.
void write_file_atomic(const std::string& path, const std::string& bytes);

// Makes `dir` and its parents, as write_file_atomic does for its file's folder.
void create_output_folder(const std::string& dir);

// The process that holds the flock() of the file or folder open as `fd`, for a message that
// names it; 0 when it cannot be told.
long lock_holder(int fd);

// The output folder of a command, for the command's whole length. Once it exists, a write into
// it or below it after it has vanished (deleted mid-run) fails with an OutputError naming the
// file, rather than making the folder again: the run stops with a one-line error instead of
// leaving a folder that holds only the outputs written after the deletion.
class OutputFolderGuard {
public:
  explicit OutputFolderGuard(const std::string& dir);
  ~OutputFolderGuard();
  OutputFolderGuard(const OutputFolderGuard&) = delete;
  OutputFolderGuard& operator=(const OutputFolderGuard&) = delete;

private:
  std::string dir_;
};

} // namespace couette
