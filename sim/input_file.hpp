#pragma once
// The kind of thing an input path names, checked before it is opened: a folder, a FIFO or a
// device given where a file is expected (or a file where a folder is) gets a message that says
// so, where opening it would read nothing, hang on a FIFO or read forever from /dev/zero.
#include <string>

namespace couette {

// "" when `path` is a regular file (or a link to one) or names nothing (the open then says so);
// else one line naming the path and what it is: "PATH: is a folder, not a WHAT", "PATH: is a
// FIFO, not a WHAT", ...
std::string not_a_regular_file(const std::string& path, const std::string& what);

// "" when `path` is a folder; else "PATH: is a file, not a WHAT" (or a FIFO, a device, ...) or
// "PATH: no such folder".
std::string not_a_folder(const std::string& path, const std::string& what);

// The whole of a file into `bytes`; false, with the system's reason in `why`, when it cannot be
// opened.
bool read_whole_file(const std::string& path, std::string& bytes, std::string& why);

} // namespace couette
