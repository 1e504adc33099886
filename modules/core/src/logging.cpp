#include "skytrack/core/logging.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

#include <mutex>

namespace skytrack {

namespace {
std::once_flag g_once;
std::shared_ptr<spdlog::logger> g_logger;
}  // namespace

std::shared_ptr<spdlog::logger> logger() {
  std::call_once(g_once, [] {
    g_logger = spdlog::stderr_color_mt("skytrack");
    g_logger->set_level(spdlog::level::warn);
    g_logger->set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  });
  return g_logger;
}

void configure_logging(const std::string& level) { logger()->set_level(spdlog::level::from_str(level)); }

}  // namespace skytrack
