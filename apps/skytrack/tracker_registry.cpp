#include <iostream>

#include "commands.hpp"
#include "skytrack/tinydrone/tinydrone_kcf_tracker.hpp"
#include "skytrack/tinydrone/tinydrone_tracker.hpp"
#include "skytrack/vision/colour_blob_tracker.hpp"
#include "skytrack/vision/kcf_tracker.hpp"

namespace skytrack::app {

vision::TrackerRegistry make_tracker_registry() {
  vision::TrackerRegistry registry;
  vision::register_opencv_trackers(registry);
  vision::register_kcf_trackers(registry);
  vision::register_colour_blob_tracker(registry);
  tinydrone::register_tinydrone_trackers(registry);
  tinydrone::register_tinydrone_kcf_trackers(registry);
  return registry;
}

void add_trackers_command(CLI::App& app, CommandRun& run) {
  auto* cmd = app.add_subcommand("trackers", "List the trackers that --tracker accepts");
  cmd->callback([&run] {
    run = [] {
      const auto registry = make_tracker_registry();
      for (const auto& name : registry.names()) std::cout << name << "\t" << registry.description(name) << "\n";
      return 0;
    };
  });
}

}  // namespace skytrack::app
