#include <iostream>

#include "commands.hpp"

namespace skytrack::app {

// Being written (issue 2); replaced before the issue is resolved.
void add_track_command(CLI::App& app, CommandRun& run) {
  auto* cmd = app.add_subcommand("track", "track (being written)");
  cmd->callback([&run] {
    run = [] {
      std::cerr << "skytrack track: not available in this build yet\n";
      return 1;
    };
  });
}

}  // namespace skytrack::app
