#pragma once
// Shared fixture for tests that run the built skytrack binary as a child process: each test gets its
// own scratch directory (kept when the test fails), and run() returns the exit code, stdout and stderr.
#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace skytrack_test {

namespace fs = std::filesystem;

struct RunResult {
  int rc = -1;
  std::string out;
  std::string err;
};

inline std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Single-quotes a string for /bin/sh.
inline std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

class BinaryTest : public ::testing::Test {
 protected:
  explicit BinaryTest(std::string prefix) : prefix_(std::move(prefix)) {}

  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / (prefix_ + info->name() + "_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

  // Runs `skytrack <args>` in the test's directory, with no display.
  RunResult run(const std::string& args) const {
    const std::string cmd = "cd " + quote(dir_.string()) + " && env -u DISPLAY -u WAYLAND_DISPLAY " + quote(SKYTRACK_BIN) +
                            " " + args + " >" + quote((dir_ / "stdout.txt").string()) + " 2>" +
                            quote((dir_ / "stderr.txt").string());
    const int status = std::system(cmd.c_str());
    RunResult r;
    r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = read_text(dir_ / "stdout.txt");
    r.err = read_text(dir_ / "stderr.txt");
    return r;
  }

  // Starts `skytrack <args>` (no shell), polls ready() every 10 ms for at most max_polls, then sends
  // `signal` unless the run has already ended, and waits for it. Returns the wait status, or nothing
  // when the run ended on its own before it was ready to be signalled (the caller skips).
  std::optional<int> run_and_signal(const std::vector<std::string>& args, const std::function<bool()>& ready,
                                    int signal, int max_polls = 6000) const {
    std::vector<std::string> all = {SKYTRACK_BIN};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) {
      ADD_FAILURE() << "cannot start " << all[0];
      return std::nullopt;
    }
    int status = 0;
    for (int i = 0; i < max_polls; ++i) {
      if (ready()) break;
      if (waitpid(pid, &status, WNOHANG) == pid) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    kill(pid, signal);
    if (waitpid(pid, &status, 0) != pid) {
      ADD_FAILURE() << "waitpid failed";
      return std::nullopt;
    }
    return status;
  }

  std::string prefix_;
  fs::path dir_;
};

}  // namespace skytrack_test
