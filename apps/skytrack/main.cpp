// skytrack: find, track and follow a target from a drone's camera. See README.md.
#include <iostream>

#include <cstdlib>

#include "commands.hpp"
#include "skytrack/core/logging.hpp"
#include "skytrack/sim/renderer.hpp"

int main(int argc, char** argv) {
  // Mesa's llvmpipe reads its thread count once, at the first renderer: rasterise on the calling thread
  // (RendererParams::threads' default) unless the user set it. The renderer checks that they agree.
  setenv(skytrack::sim::kLlvmpipeThreadsEnv, "0", 0);
  CLI::App app{"skytrack: vision-based target tracking and following for multirotor drones"};
  app.require_subcommand(1);
  std::string log_level = "warn";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));

  skytrack::app::CommandRun run;
  skytrack::app::add_track_command(app, run);
  skytrack::app::add_bench_command(app, run);
  skytrack::app::add_trackers_command(app, run);
  skytrack::app::add_sim_command(app, run);
  skytrack::app::add_follow_command(app, run);
  skytrack::app::add_tlog_command(app, run);
  skytrack::app::add_delay_command(app, run);
  app.footer(
      "Run `skytrack COMMAND --help` for the options of a command.\n"
      "Start with `skytrack track`: it tracks the drone in the built-in clip and writes out/track/.\n"
      "Exit status: 0 done, 1 bad input or I/O error, 2 bad command line.");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  skytrack::configure_logging(log_level);
  try {
    return run ? run() : 2;
  } catch (const std::exception& e) {
    std::cerr << "skytrack: internal error: " << e.what() << "\n";
    return 1;
  }
}
