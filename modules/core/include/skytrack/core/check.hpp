#pragma once
// Always-on invariant checks. A failed check is a programming error (not bad input: bad input
// gets a Result). It throws skytrack::InvariantError so tests can observe it and apps can report it.

#include <stdexcept>
#include <string>

namespace skytrack {

class InvariantError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

[[noreturn]] void fail_check(const char* expr, const char* file, int line, const std::string& message);

}  // namespace skytrack

#define SKYTRACK_CHECK(cond, message)                                             \
  do {                                                                            \
    if (!(cond)) ::skytrack::fail_check(#cond, __FILE__, __LINE__, (message));    \
  } while (false)
