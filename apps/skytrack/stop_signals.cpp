#include "stop_signals.hpp"

namespace skytrack::app {
namespace {

volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }

}  // namespace

StopSignals::StopSignals() {
  g_stop_signal = 0;
  prev_int_ = std::signal(SIGINT, on_stop_signal);
  prev_term_ = std::signal(SIGTERM, on_stop_signal);
}

StopSignals::~StopSignals() {
  std::signal(SIGINT, prev_int_);
  std::signal(SIGTERM, prev_term_);
}

int StopSignals::received() { return g_stop_signal; }

}  // namespace skytrack::app
