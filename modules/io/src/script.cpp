#include "skytrack/io/script.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

extern char** environ;

namespace fs = std::filesystem;

namespace skytrack::io {
namespace {

std::string last_nonempty_line(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

}  // namespace

std::string find_script(const std::string& name, const std::string& source_dir) {
  std::vector<fs::path> candidates;
  if (!source_dir.empty()) candidates.push_back(fs::path(source_dir) / "scripts" / name);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    candidates.push_back(exe.parent_path() / name);
    candidates.push_back(exe.parent_path() / ".." / "share" / "skytrack" / name);
  }
  for (const auto& c : candidates)
    if (fs::is_regular_file(c, ec)) return c.string();
  return {};
}

std::vector<std::string> python_interpreters() {
  std::vector<std::string> out;
  if (const char* env = std::getenv("SKYTRACK_PYTHON"); env && *env) out.emplace_back(env);
  out.emplace_back("python3");
  out.emplace_back("/usr/bin/python3");
  return out;
}

Status run_script(const std::vector<std::string>& interpreters, const std::string& script,
                  const std::vector<std::string>& args, const std::string& log_path) {
  std::error_code ec;
  if (script.empty() || !fs::is_regular_file(script, ec))
    return make_error(ErrorCode::kNotFound, script.empty() ? std::string("plot script not found") : script + ": plot script not found");
  if (interpreters.empty()) return make_error(ErrorCode::kInvalidArgument, "no python interpreter to run " + script);
  std::string failures;
  for (const auto& py : interpreters) {
    const int fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd < 0) return make_error(ErrorCode::kIoError, log_path + ": cannot open for writing");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fd, STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, fd, STDERR_FILENO);
    posix_spawn_file_actions_addclose(&actions, fd);
    std::vector<std::string> argv_s = {py, script};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    const int rc = posix_spawnp(&pid, py.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(fd);
    if (rc != 0) {
      failures += (failures.empty() ? "" : "; ") + py + ": cannot run (" + std::strerror(rc) + ")";
      continue;
    }
    int wstatus = 0;
    while (waitpid(pid, &wstatus, 0) < 0 && errno == EINTR) {
    }
    if (WIFEXITED(wstatus) && WEXITSTATUS(wstatus) == 0) return ok_status();
    const std::string msg = last_nonempty_line(log_path);
    const int code = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1;
    failures += (failures.empty() ? "" : "; ") + py + ": " +
                (code >= 0 ? "exit code " + std::to_string(code) + (code == 3 ? " (no matplotlib)" : "")
                           : std::string("killed by a signal")) +
                (msg.empty() ? "" : " (" + msg + ")");
  }
  return make_error(ErrorCode::kUnsupported, failures + "; see " + log_path);
}

}  // namespace skytrack::io
