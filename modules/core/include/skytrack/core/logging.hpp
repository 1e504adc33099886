#pragma once
// Logging through one spdlog logger named "skytrack". Libraries log only through logger(); the app
// decides where it goes (stderr by default) and at what level. Library code never prints directly.

#include <spdlog/spdlog.h>

#include <memory>
#include <string>

namespace skytrack {

std::shared_ptr<spdlog::logger> logger();
// Called once by apps: level is one of trace, debug, info, warn, error, off.
void configure_logging(const std::string& level);

}  // namespace skytrack
