#pragma once
// Running the built `couette` from a test: output and exit code, or a child process to kill.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace couette_test {

namespace fs = std::filesystem;

// A fresh folder per test (ctest may run tests in parallel).
inline fs::path scratch(const std::string& prefix) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  fs::path p = fs::temp_directory_path() / (prefix + std::to_string(::getpid()) + "_" +
                                            info->test_suite_name() + "_" + info->name());
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

struct Run {
  int code;
  std::string out;
};

// `couette ARGS` through the shell (ARGS quoted by the caller), stdout and stderr together.
inline Run run_couette(const std::string& args, const std::string& env = "") {
  const std::string cmd = env + " " + std::string(COUETTE_EXE) + " " + args + " 2>&1";
  FILE* f = ::popen(cmd.c_str(), "r");
  EXPECT_NE(f, nullptr);
  Run r{-1, ""};
  char buf[4096];
  while (std::fgets(buf, sizeof buf, f)) r.out += buf;
  const int status = ::pclose(f);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline std::string q(const std::string& s) { return "'" + s + "'"; }

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// `couette ARGS` as a child process (stderr and stdout to `log`), for signals and kill -9.
inline pid_t spawn(const std::string& args, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string cmd =
        "exec " + std::string(COUETTE_EXE) + " " + args + " > " + q(log.string()) + " 2>&1";
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

// Exit code, or 128 + signal for a child killed by one.
inline int wait_child(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

} // namespace couette_test
