#pragma once
// SIGINT and SIGTERM while a command runs: they only set a flag that the command's loop polls, so that
// it stops after the frame in hand with every output written; the previous handlers come back when
// the StopSignals goes out of scope.

#include <csignal>

namespace skytrack::app {

class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  // The signal that asked to stop, 0 while none did.
  [[nodiscard]] static int received();

 private:
  void (*prev_int_)(int) = SIG_DFL;
  void (*prev_term_)(int) = SIG_DFL;
};

}  // namespace skytrack::app
