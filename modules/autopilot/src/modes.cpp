#include "skytrack/autopilot/modes.hpp"

namespace skytrack::autopilot {

namespace {
constexpr uint32_t px4(uint32_t main, uint32_t sub = 0) { return (main << 16) | (sub << 24); }
constexpr uint32_t kPx4Offboard = px4(6);
constexpr uint32_t kPx4Hold = px4(4, 3);
constexpr uint32_t kPx4Land = px4(4, 6);
constexpr uint32_t kPx4Rtl = px4(4, 5);
constexpr uint32_t kApmGuided = 4;
constexpr uint32_t kApmLoiter = 5;
constexpr uint32_t kApmRtl = 6;
constexpr uint32_t kApmLand = 9;
}  // namespace

const char* to_string(Autopilot a) {
  switch (a) {
    case Autopilot::kPx4: return "PX4";
    case Autopilot::kArduPilot: return "ArduPilot";
    case Autopilot::kUnknown: break;
  }
  return "unknown";
}

Autopilot autopilot_from_heartbeat(uint8_t mav_autopilot) {
  if (mav_autopilot == 12) return Autopilot::kPx4;
  if (mav_autopilot == 3) return Autopilot::kArduPilot;
  return Autopilot::kUnknown;
}

std::string mode_name(Autopilot a, uint32_t custom_mode) {
  if (a == Autopilot::kPx4) {
    const uint32_t main = (custom_mode >> 16) & 0xFF;
    const uint32_t sub = (custom_mode >> 24) & 0xFF;
    static const char* kMain[] = {"?", "MANUAL", "ALTCTL", "POSCTL", "AUTO", "ACRO", "OFFBOARD", "STABILIZED", "RATTITUDE"};
    static const char* kAuto[] = {"?", "READY", "TAKEOFF", "LOITER", "MISSION", "RTL", "LAND"};
    std::string name = main < std::size(kMain) ? kMain[main] : "MAIN" + std::to_string(main);
    if (main == 4) name += std::string(".") + (sub < std::size(kAuto) ? kAuto[sub] : std::to_string(sub));
    return name;
  }
  if (a == Autopilot::kArduPilot) {
    switch (custom_mode) {
      case 0: return "STABILIZE";
      case 1: return "ACRO";
      case 2: return "ALT_HOLD";
      case 3: return "AUTO";
      case 4: return "GUIDED";
      case 5: return "LOITER";
      case 6: return "RTL";
      case 9: return "LAND";
      case 16: return "POSHOLD";
      case 17: return "BRAKE";
      default: return "MODE" + std::to_string(custom_mode);
    }
  }
  return "custom " + std::to_string(custom_mode);
}

std::optional<uint32_t> custom_mode_for(Autopilot a, onboard::FlightMode mode) {
  using onboard::FlightMode;
  if (a == Autopilot::kPx4) {
    switch (mode) {
      case FlightMode::kGuided: return kPx4Offboard;
      case FlightMode::kHold: return kPx4Hold;
      case FlightMode::kLand: return kPx4Land;
      case FlightMode::kReturn: return kPx4Rtl;
    }
  }
  if (a == Autopilot::kArduPilot) {
    switch (mode) {
      case FlightMode::kGuided: return kApmGuided;
      case FlightMode::kHold: return kApmLoiter;
      case FlightMode::kLand: return kApmLand;
      case FlightMode::kReturn: return kApmRtl;
    }
  }
  return std::nullopt;
}

SetModeParams set_mode_params(Autopilot a, uint32_t custom_mode) {
  if (a == Autopilot::kPx4)
    return {static_cast<float>((custom_mode >> 16) & 0xFF), static_cast<float>((custom_mode >> 24) & 0xFF)};
  return {static_cast<float>(custom_mode), 0.0F};
}

bool is_guided(Autopilot a, uint32_t custom_mode) {
  if (a == Autopilot::kPx4) return ((custom_mode >> 16) & 0xFF) == 6;
  if (a == Autopilot::kArduPilot) return custom_mode == kApmGuided;
  return false;
}

}  // namespace skytrack::autopilot
