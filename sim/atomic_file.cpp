#include "sim/atomic_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <vector>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include "sim/input_file.hpp"

namespace couette {

namespace {
[[noreturn]] void fail(const std::string& path, const char* doing, int err) {
  throw OutputError(path + ": cannot " + doing + " (" + std::strerror(err) + ")");
}

namespace fs = std::filesystem;

// The guarded output folders (absolute, normal form) and whether each has existed yet.
struct Guarded {
  fs::path dir;
  bool made;
  int lock_fd = -1; // the folder, flock()ed by the first guard of it in this process
};
std::mutex guards_mutex;
std::vector<Guarded> guards;

fs::path absolute_normal(const fs::path& p) {
  std::error_code ec;
  fs::path a = fs::absolute(p, ec);
  a = (ec ? p : a).lexically_normal();
  return a.has_filename() ? a : a.parent_path(); // "out/" and "out" are one folder
}

bool within(const fs::path& p, const fs::path& dir) {
  return std::mismatch(dir.begin(), dir.end(), p.begin(), p.end()).first == dir.end();
}

// Throws when `folder` lies in a guarded folder that existed and is gone; `path` is what was
// about to be written there, for the message.
void check_guards(const fs::path& folder, const std::string& path) {
  const fs::path f = absolute_normal(folder);
  const std::lock_guard lock(guards_mutex);
  for (auto& g : guards) {
    if (!within(f, g.dir)) continue;
    std::error_code ec;
    if (fs::is_directory(g.dir, ec)) g.made = true;
    else if (g.made)
      throw OutputError(path + ": cannot write (its output folder " + g.dir.string() +
                        " was removed during the run)");
  }
}

void make_folders(const fs::path& dir, const std::string& path) {
  check_guards(dir, path);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec && !fs::is_directory(dir)) {
    // --out naming a file or a device: say what is there rather than "Not a directory".
    std::error_code there;
    if (fs::exists(dir, there))
      throw OutputError(not_a_folder(dir.string(), "folder") + " (an output folder is expected)");
    fail(dir.string(), "create the folder", ec.value());
  }
  check_guards(dir, path); // marks the guarded folders it made as made
}

void sync_folder(const std::filesystem::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return; // the rename is done; a folder that cannot be opened cannot be synced
  ::fsync(fd);
  ::close(fd);
}
} // namespace

// Linux's /proc/locks: "1: FLOCK ADVISORY WRITE PID MAJ:MIN:INODE 0 EOF", device numbers in hex.
long lock_holder(int fd) {
  struct stat st {};
  if (::fstat(fd, &st) != 0) return 0;
  std::ifstream locks("/proc/locks");
  std::string line;
  while (std::getline(locks, line)) {
    std::istringstream is(line);
    std::string id, type, mode, access, where;
    long pid = 0;
    if (!(is >> id >> type >> mode >> access >> pid >> where) || type != "FLOCK") continue;
    unsigned maj = 0, min = 0;
    unsigned long long ino = 0;
    if (std::sscanf(where.c_str(), "%x:%x:%llu", &maj, &min, &ino) == 3 && ino == st.st_ino &&
        maj == major(st.st_dev) && min == minor(st.st_dev))
      return pid;
  }
  return 0;
}

void create_output_folder(const std::string& dir) { make_folders(dir, dir); }

OutputFolderGuard::OutputFolderGuard(const std::string& dir) : dir_(dir) {
  const fs::path d = absolute_normal(dir);
  std::error_code ec;
  const bool exists = fs::is_directory(d, ec);
  {
    const std::lock_guard lock(guards_mutex);
    const bool held =
        std::any_of(guards.begin(), guards.end(), [&](const Guarded& g) { return g.dir == d; });
    guards.push_back({d, exists});
    if (held) return;
  }
  // Two commands writing into one folder would mix their files: the second is refused while the
  // first runs (the lock goes with the process, also when it is killed).
  const auto forget = [] {
    const std::lock_guard lock(guards_mutex);
    guards.pop_back();
  };
  try {
    create_output_folder(d.string());
  } catch (...) {
    forget();
    throw;
  }
  const int fd = ::open(d.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0 && ::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    const long holder = err == EWOULDBLOCK ? lock_holder(fd) : 0;
    ::close(fd);
    forget();
    if (err == EWOULDBLOCK)
      throw OutputError(d.string() + ": the folder is in use by " +
                        (holder > 0 ? "pid " + std::to_string(holder) : "another process") +
                        " (another couette command writing into it); wait for it to end or "
                        "give another --out");
    fail(d.string(), "lock the folder", err);
  }
  const std::lock_guard lock(guards_mutex);
  guards.back().lock_fd = fd;
}
OutputFolderGuard::~OutputFolderGuard() {
  const fs::path d = absolute_normal(dir_);
  const std::lock_guard lock(guards_mutex);
  const auto it =
      std::find_if(guards.rbegin(), guards.rend(), [&](const Guarded& g) { return g.dir == d; });
  if (it == guards.rend()) return;
  if (it->lock_fd >= 0) ::close(it->lock_fd);
  guards.erase(std::next(it).base());
}

void write_file_atomic(const std::string& path, const std::string& bytes) {
  const fs::path p(path);
  const fs::path folder = p.has_parent_path() ? p.parent_path() : fs::path(".");
  make_folders(folder, path);
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int err = errno;
    check_guards(folder, path); // the folder removed since make_folders: say so
    fail(path, "write", err);
  }
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t k = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) {
      const int err = k < 0 ? errno : ENOSPC;
      ::close(fd);
      ::unlink(tmp.c_str());
      fail(path, "write", err);
    }
    done += static_cast<std::size_t>(k);
  }
  // Data on disk before the rename makes it visible; the folder's entry on disk after it.
  if (::fsync(fd) != 0 && errno != EINVAL) {
    const int err = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    fail(path, "write", err);
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail(path, "write", err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    check_guards(folder, path);
    // The temporary file vanished between its write and its rename: the folder is being
    // emptied (a removal caught half way, which check_guards cannot see yet).
    if (err == ENOENT)
      throw OutputError(path + ": cannot write (a file in its output folder " +
                        absolute_normal(folder).string() + " was removed during the run)");
    fail(path, "replace", err);
  }
  sync_folder(p.parent_path());
}

} // namespace couette
