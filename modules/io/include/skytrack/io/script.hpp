#pragma once
// Running the project's Python plotting scripts (scripts/*.py, matplotlib) from C++: where a script is,
// which interpreters to try, and one run with its output kept in a log. The one place that spawns a process.

#include <string>
#include <vector>

#include "skytrack/core/result.hpp"

namespace skytrack::io {

// scripts/<name> of the source tree the binary was built from (source_dir), else next to the executable,
// else ../share/skytrack beside it. Empty when none exists.
std::string find_script(const std::string& name, const std::string& source_dir);

// Interpreters to try in order: $SKYTRACK_PYTHON, python3 on PATH, /usr/bin/python3 (a PATH python3 from a
// virtual environment or pyenv may lack matplotlib while Debian's has it).
std::vector<std::string> python_interpreters();

// Runs `interpreter script args...` with each interpreter in turn until one exits 0; stdout and stderr go
// to log_path (appended). Error naming each interpreter's failure and the script's last message.
Status run_script(const std::vector<std::string>& interpreters, const std::string& script,
                  const std::vector<std::string>& args, const std::string& log_path);

}  // namespace skytrack::io
