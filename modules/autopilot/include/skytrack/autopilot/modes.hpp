#pragma once
// What each autopilot calls its flight modes on the wire: HEARTBEAT.custom_mode and the parameters of
// MAV_CMD_DO_SET_MODE. Pure tables, from the autopilots' sources:
//   PX4 (src/modules/commander/px4_custom_mode.h): custom_mode = main_mode << 16 | sub_mode << 24;
//     main modes MANUAL 1, ALTCTL 2, POSCTL 3, AUTO 4, ACRO 5, OFFBOARD 6, STABILIZED 7;
//     AUTO sub modes READY 1, TAKEOFF 2, LOITER 3 (Hold), MISSION 4, RTL 5, LAND 6.
//     DO_SET_MODE: param1 = MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, param2 = main mode, param3 = sub mode.
//   ArduCopter (ArduCopter/mode.h, enum class Mode::Number): custom_mode = mode number;
//     STABILIZE 0, ALT_HOLD 2, AUTO 3, GUIDED 4, LOITER 5, RTL 6, LAND 9, BRAKE 17 ...
//     DO_SET_MODE: param1 = MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, param2 = mode number.

#include <cstdint>
#include <optional>
#include <string>

#include "skytrack/onboard/vehicle_link.hpp"

namespace skytrack::autopilot {

enum class Autopilot { kUnknown, kPx4, kArduPilot };
const char* to_string(Autopilot a);

// From HEARTBEAT.autopilot (MAV_AUTOPILOT_PX4 = 12, MAV_AUTOPILOT_ARDUPILOTMEGA = 3).
Autopilot autopilot_from_heartbeat(uint8_t mav_autopilot);

// The mode an autopilot reports, by its own name ("OFFBOARD", "AUTO.LOITER", "GUIDED", ...).
std::string mode_name(Autopilot a, uint32_t custom_mode);

// The custom mode that realises one of the runner's flight modes (none: the autopilot has none).
std::optional<uint32_t> custom_mode_for(Autopilot a, onboard::FlightMode mode);

// DO_SET_MODE's param2 and param3 for that custom mode.
struct SetModeParams {
  float param2 = 0.0F;
  float param3 = 0.0F;
};
SetModeParams set_mode_params(Autopilot a, uint32_t custom_mode);

// Whether custom_mode is the mode in which the autopilot follows our set-points.
bool is_guided(Autopilot a, uint32_t custom_mode);

}  // namespace skytrack::autopilot
