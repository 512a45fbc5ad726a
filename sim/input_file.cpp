#include "sim/input_file.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include <sys/stat.h>

namespace couette {

namespace {
// What stat() says `path` is, in the words of a message; "" for nothing there.
std::string kind_of(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return "";
  switch (st.st_mode & S_IFMT) {
    case S_IFREG: return "a file";
    case S_IFDIR: return "a folder";
    case S_IFIFO: return "a FIFO";
    case S_IFCHR: return "a character device";
    case S_IFBLK: return "a block device";
    case S_IFSOCK: return "a socket";
    default: return "not a file";
  }
}
} // namespace

std::string not_a_regular_file(const std::string& path, const std::string& what) {
  const std::string kind = kind_of(path);
  if (kind == "a file") return "";
  if (kind.empty()) return "";
  return path + ": is " + kind + ", not a " + what;
}

std::string not_a_folder(const std::string& path, const std::string& what) {
  const std::string kind = kind_of(path);
  if (kind == "a folder") return "";
  if (kind.empty()) return path + ": no such folder";
  return path + ": is " + kind + ", not a " + what;
}

bool read_whole_file(const std::string& path, std::string& bytes, std::string& why) {
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    why = errno ? std::strerror(errno) : "cannot be opened";
    return false;
  }
  std::ostringstream os;
  os << in.rdbuf();
  bytes = os.str();
  return true;
}

} // namespace couette
